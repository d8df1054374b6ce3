"""The kinematic vector env's step for all K copies in one compiled call (numba): the remembered
exact step looked up in the table of joint states (`vector_env.JointStateTable`), composed onto the
pose (SE(2)), the reward of Eqs. 8-10, the observation and the episode's bookkeeping.

Each function below is the numpy code it replaces written as loops over the leading batch axis,
operation for operation in the same order, so the numbers are the same to the bit (the tests in
tests/test_env_speed_paths.py step it beside the Python step): `compose_step` is
`KinematicRobot.compose_step` (`se2_compose`, `wrap_angle`), `task_reward` is
`RewardConfig.__call__`. Python's float `%` (numba implements CPython's) is numpy's remainder, and
cos and sin are the C library's, as numpy's are for float64 on this platform.

Imported only by the step that uses it (numba and its LLVM cost about 100 MB of memory): a run on
the torch engine, which never loads numba, keeps the Python step. Compiled on first use and cached
next to this file (cache=True).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}

#: `vector_step`'s return for an action outside [0, n_actions)
BAD_ACTION = -1
#: `vector_step`'s return when some copy's (joint state, action) is not in the table yet
NOT_IN_TABLE = -2

#: the rows of `vector_step`'s float output (9, K)
REWARD, DX, DY, DTHETA, X, Y, THETA, THETA_UNWRAPPED, TIME = range(9)
#: the rows of its bool output (3 + n_joints, K): at_limit of joint j is row AT_LIMIT + j
REJECTED, TRUNCATED, RESETTING, AT_LIMIT = range(4)
#: the columns of the table's steps (S, n_actions, 5 + n_joints): at_limit of joint j is AT_LIMIT + j
NEXT, MOTION_X, MOTION_Y, MOTION_THETA, STEP_REJECTED, STEP_AT_LIMIT = range(6)
#: the entries of its parameter vector (`reward_parameters`)
ROTATION, SIGN, C1, C2, C3, T_INTERVAL, MAX_STEPS, OBSERVE_THETA, ZERO = range(9)


def reward_parameters(reward_fn, t_interval: float, max_episode_steps, observe_theta: bool, zero: float):
    """The float64 parameter vector `vector_step` reads: a RewardConfig's task (rotation, the sign
    of progress) and weights c1, c2, c3, the step's duration, the episode length (-1: none), whether
    theta is observed and P0's threshold (snake_env.ZERO_DISPLACEMENT)."""
    sign = 1.0 if reward_fn.task in ("forward", "rotate_left") else -1.0
    steps = -1.0 if max_episode_steps is None else float(max_episode_steps)
    return np.array(
        [float(reward_fn.rotation), sign, reward_fn.c1, reward_fn.c2, reward_fn.c3, t_interval, steps,
         float(observe_theta), zero],
    )  # fmt: skip


@nb.njit(**_JIT)
def wrap_angle(theta):
    """`robots.wrap_angle` of one angle: to (-pi, pi], -pi mapped to pi."""
    wrapped = (theta + np.pi) % (2.0 * np.pi) - np.pi
    return np.pi if wrapped == -np.pi else wrapped


@nb.njit(**_JIT)
def compose_step(pose, motion, rejected, end_pose, dtheta):
    """`KinematicRobot.compose_step` for (K,) rows: the relative motion (K, 3), in the frame at the
    step's start, composed onto `pose` (K, 3) by the SE(2) product g h (`se2_compose`), theta
    wrapped; a rejected step stays put. Writes end_pose (K, 3) and dtheta (K,)."""
    for k in range(pose.shape[0]):
        if rejected[k]:
            end_pose[k, 0], end_pose[k, 1], end_pose[k, 2] = pose[k, 0], pose[k, 1], pose[k, 2]
            dtheta[k] = 0.0
        else:
            c, s = np.cos(pose[k, 2]), np.sin(pose[k, 2])
            end_pose[k, 0] = pose[k, 0] + c * motion[k, 0] - s * motion[k, 1]
            end_pose[k, 1] = pose[k, 1] + s * motion[k, 0] + c * motion[k, 1]
            end_pose[k, 2] = wrap_angle(pose[k, 2] + motion[k, 2])
            dtheta[k] = motion[k, 2]


@nb.njit(**_JIT)
def progress(dx, dtheta, rotation, sign, out):
    """`RewardConfig.progress`: the displacement in the task's direction, +x forward, -x backward,
    +theta rotate_left, -theta rotate_right, for (K,) rows."""
    for k in range(dx.shape[0]):
        out[k] = sign * (dtheta[k] if rotation else dx[k])


@nb.njit(**_JIT)
def penalty_p0(progress, zero, out):
    """P0 of Eqs. 8 and 10: 1 where the step made no progress (|progress| < `zero`), else 0."""
    for k in range(progress.shape[0]):
        out[k] = 1.0 if abs(progress[k]) < zero else 0.0


@nb.njit(**_JIT)
def heading_term(theta_new, out):
    """R_theta of Eq. 9 for (K,) headings: 1 within pi/4 of the x axis, pi/4 - |theta| beyond."""
    for k in range(theta_new.shape[0]):
        heading = abs(wrap_angle(theta_new[k]))
        out[k] = 1.0 if heading <= np.pi / 4 else np.pi / 4 - heading


@nb.njit(**_JIT)
def translation_reward(progress, p0, r_theta, c1, c2, c3, out):
    """Eq. 8 (forward, backward): c1 progress - c2 P0 + c3 R_theta, for (K,) rows."""
    for k in range(progress.shape[0]):
        out[k] = c1 * progress[k] - c2 * p0[k] + c3 * r_theta[k]


@nb.njit(**_JIT)
def rotation_reward(progress, p0, c1, c2, out):
    """Eq. 10 (rotate_left, rotate_right): c1 progress - c2 P0, for (K,) rows."""
    for k in range(progress.shape[0]):
        out[k] = c1 * progress[k] - c2 * p0[k]


@nb.njit(**_JIT)
def task_reward(dx, dtheta, theta_new, params, out):
    """`RewardConfig.__call__`: Eq. 8 with Eq. 9's heading term, or Eq. 10, for (K,) steps."""
    n = dx.shape[0]
    p, p0 = np.empty(n), np.empty(n)
    progress(dx, dtheta, params[ROTATION] != 0.0, params[SIGN], p)
    penalty_p0(p, params[ZERO], p0)
    if params[ROTATION] != 0.0:
        rotation_reward(p, p0, params[C1], params[C2], out)
    else:
        r_theta = np.empty(n)
        heading_term(theta_new, r_theta)
        translation_reward(p, p0, r_theta, params[C1], params[C2], params[C3], out)


@nb.njit(**_JIT)
def _same_angles(a, b):
    """a == b as bytes (the table's key): equal, and zeros of the same sign."""
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


@nb.njit(**_JIT)
def in_table(actions, alpha, ids, table_alpha, n_states, table_steps):
    """0 when every copy's state id `ids[k]` is a state of the table with exactly its joint angles
    and the step of its action is known; BAD_ACTION or NOT_IN_TABLE otherwise."""
    n_joints, n_actions = alpha.shape[1], table_steps.shape[1]
    for k in range(actions.shape[0]):
        if actions[k] < 0 or actions[k] >= n_actions:
            return BAD_ACTION
    for k in range(actions.shape[0]):
        s = ids[k]
        if s < 0 or s >= n_states or table_steps[s, actions[k], NEXT] < 0.0:
            return NOT_IN_TABLE
        for j in range(n_joints):
            if not _same_angles(alpha[k, j], table_alpha[s, j]):
                return NOT_IN_TABLE
    return 0


@nb.njit(**_JIT)
def table_motion(actions, ids, table_steps, flags):
    """Each copy's step from the table: its body-frame motion (K, 3) and the joint state it ends in
    (K,); rejected and at_limit written into flags."""
    n_copies, n_joints = actions.shape[0], flags.shape[0] - AT_LIMIT
    motion, after = np.empty((n_copies, 3)), np.empty(n_copies, np.int64)
    for k in range(n_copies):
        step = table_steps[ids[k], actions[k]]
        motion[k, 0], motion[k, 1], motion[k, 2] = step[MOTION_X], step[MOTION_Y], step[MOTION_THETA]
        flags[REJECTED, k] = step[STEP_REJECTED] != 0.0
        for j in range(n_joints):
            flags[AT_LIMIT + j, k] = step[STEP_AT_LIMIT + j] != 0.0
        after[k] = np.int64(step[NEXT])
    return motion, after


@nb.njit(**_JIT)
def vector_step(
    actions, pose, alpha, theta_unwrapped, elapsed, autoreset, ids,
    table_alpha, n_states, table_steps, params, obs, floats, flags,
):  # fmt: skip
    """SnakeVectorEnv.step for K copies, in place: action `actions[k]` of copy k from its joint
    state `ids[k]` of the table (`JointStateTable`: angles (S, n), steps (S, A, 5 + n) = the state
    it ends in, motion x, y, theta, rejected, at_limit per joint), composed onto pose (K, 3);
    alpha (K, n), theta_unwrapped and elapsed advanced, ids moved on. Writes the observation
    (K, n_obs) float32, floats (9, K) (reward, dx, dy, dtheta, x, y, theta, theta_unwrapped, time)
    and flags (3 + n, K) (rejected, truncated, resetting, at_limit per joint). The copies that were truncated
    at the last step (`autoreset`) get reward 0 and no motion, as Gymnasium's next-step autoreset:
    their reset is the caller's (their generators are Python's), and autoreset becomes truncated.

    Returns the number of copies to reset, or BAD_ACTION / NOT_IN_TABLE with nothing written."""
    n_copies, n_joints = alpha.shape
    status = in_table(actions, alpha, ids, table_alpha, n_states, table_steps)
    if status != 0:
        return status
    motion, after = table_motion(actions, ids, table_steps, flags)
    rejected, end_pose, dtheta = flags[REJECTED], np.empty((n_copies, 3)), floats[DTHETA]
    compose_step(pose, motion, rejected, end_pose, dtheta)
    dx, dy = floats[DX], floats[DY]
    for k in range(n_copies):
        dx[k], dy[k] = end_pose[k, 0] - pose[k, 0], end_pose[k, 1] - pose[k, 1]
    rewards = floats[REWARD]
    task_reward(dx, dtheta, end_pose[:, 2], params, rewards)
    max_steps, resets = params[MAX_STEPS], 0
    for k in range(n_copies):
        resetting = autoreset[k]
        flags[RESETTING, k] = resetting
        for i in range(3):
            pose[k, i] = end_pose[k, i]
        for j in range(n_joints):
            alpha[k, j] = table_alpha[after[k], j]
        ids[k] = after[k]
        theta_unwrapped[k] = theta_unwrapped[k] + dtheta[k]
        elapsed[k] += 1
        if resetting:  # the caller resets this copy: no reward, no motion, not truncated
            resets += 1
            rewards[k], dx[k], dtheta[k], dy[k] = 0.0, 0.0, 0.0, 0.0
            rejected[k] = False
            for j in range(n_joints):
                flags[AT_LIMIT + j, k] = False
        truncated = not resetting and max_steps >= 0 and elapsed[k] >= max_steps
        flags[TRUNCATED, k] = truncated
        autoreset[k] = truncated
        floats[X, k], floats[Y, k], floats[THETA, k] = pose[k, 0], pose[k, 1], pose[k, 2]
        floats[THETA_UNWRAPPED, k] = theta_unwrapped[k]
        floats[TIME, k] = elapsed[k] * params[T_INTERVAL]
        for j in range(n_joints):
            obs[k, j] = np.float32(alpha[k, j])
        if params[OBSERVE_THETA] != 0.0:
            obs[k, n_joints] = np.float32(pose[k, 2])
    return resets
