"""Symmetries of the learning setup, for augmenting stored transitions (paper §4.1, §5.1).

Two maps send a transition the env produced to another the env would produce:

- time reversal: the robots are driftless (xi = -A(alpha) alpha_dot), so joint velocity -a from s'
  retraces the same joint path backwards and undoes the motion exactly; the reverse transition is
  (s', -a, r', s) with r' computed from the inverse displacement. It holds for a step that was not
  rejected and in which no joint was stopped by its limit (otherwise -a from s' takes another path).
- mirror: reflecting the robot in its reference link's axis maps (alpha, theta, y) -> (-alpha, -theta,
  -y) and the action a -> -a; world x is unchanged, so forward/backward rewards are invariant and
  left/right swap. It needs joint limits symmetric about 0 and a robot whose physics is mirror
  symmetric: the swimmer (either frame). The wheeled robot's box a1 in [-pi/2, 0], a2 in [0, pi/2] maps
  outside itself, so the mirror does not hold there.

`check_symmetry` tests a map numerically on random steps of the real robot; `validate` runs it, so a
configuration asks only for maps its robot has.
"""

from __future__ import annotations

import numpy as np

from ..robots.base import wrap_angle
from . import SnakeEnv, sample_alpha

SYMMETRIES = ("time_reversal", "mirror")


def action_inverse(action_values: np.ndarray) -> np.ndarray:
    """Index of the action with velocities -a for every action; -1 where none exists."""
    values = np.asarray(action_values)
    target = -values
    index = np.full(len(values), -1)
    for a, t in enumerate(target):
        match = np.flatnonzero(np.all(np.abs(values - t) < 1e-12, axis=1))
        if len(match):
            index[a] = match[0]
    return index


def check_symmetry(env: SnakeEnv, name: str, n: int = 64, seed: int = 0) -> str | None:
    """None if the map `name` holds for this env's robot on n random steps, else why not."""
    if name not in SYMMETRIES:
        return f"unknown symmetry (choose from {list(SYMMETRIES)})"
    robot, values = env.robot, env.action_values
    inverse = action_inverse(values)
    if (inverse < 0).any():
        return "the action set is not closed under a -> -a"
    rng = np.random.default_rng(seed)
    limits = robot.joint_limits
    if name == "mirror" and not np.allclose(limits[:, 0], -limits[:, 1]):
        return f"joint limits {limits.tolist()} are not symmetric about 0"
    checked = 0
    for _ in range(20 * n):
        if checked == n:
            break
        alpha = sample_alpha(robot, rng)
        a = int(rng.integers(len(values)))
        theta = rng.uniform(-np.pi, np.pi)
        pose = np.array([0.3, -0.2, theta])
        out = robot.step(pose, alpha, values[a], env.t_interval)
        if out.rejected or out.at_limit.any():
            continue
        if name == "time_reversal":
            back = robot.step(out.pose, out.alpha, values[inverse[a]], env.t_interval)
            expected_alpha, expected_pose = alpha, pose
        else:
            mirrored = pose * [1, -1, -1]
            if robot.singularity_distance(-alpha) < robot.singularity_margin:
                continue
            back = robot.step(mirrored, -alpha, values[inverse[a]], env.t_interval)
            expected_alpha, expected_pose = -out.alpha, out.pose * [1, -1, -1]
        error = max(
            np.abs(back.alpha - expected_alpha).max(),
            np.abs(back.pose[:2] - expected_pose[:2]).max(),
            abs(np.angle(np.exp(1j * (back.pose[2] - expected_pose[2])))),
        )
        if back.rejected or error > 1e-8:
            return f"a random step maps to a different motion (error {error:.2g})"
        checked += 1
    if checked < n:
        return "too few steps to check it on"
    return None


def heading_shifts(n: int) -> np.ndarray:
    """The n headings a transition is relabelled at: 2 pi j / (n + 1), j = 1..n (none: n = 0)."""
    return 2.0 * np.pi * np.arange(1, n + 1) / (n + 1)


class Augmenter:
    """Adds the images of each stored transition under the configured maps (time reversal, mirror,
    and their composition when both are asked for) and, with `headings` = n, the transition itself
    at n other headings. Works on the seed-batched arrays of the loop.

    Heading relabels: a kinematic snake is SE(2)-invariant, so the body motion of an action from
    (alpha, theta) is the same from (alpha, theta + phi), the world displacement rotated by phi. The
    relabelled transition is ((alpha, theta + phi), a, r, (alpha', theta' + phi)) with r the env's own
    reward of the rotated displacement (dx cos phi - dy sin phi, dtheta, theta' + phi): exactly the
    step the env takes from the rotated pose (tested), no model learned. It holds under latency too
    (snake_dqn.envs.delay): the pending actions are joint velocities, which a heading does not change,
    and the displacement in `info` is the executed action's; the heading is the observation's entry
    after the joint angles, wherever the pending actions follow it."""

    def __init__(self, names: list[str], env, reward_fn, reward_scale: float = 1.0, headings: int = 0):
        self.names = list(names)
        self.reward_fn, self.scale = reward_fn, reward_scale
        self.inverse = action_inverse(env.action_values)
        # the heading's column: after the joint angles, before any pending actions
        self.theta = env.robot.n_joints
        self.shifts = heading_shifts(int(headings))

    def images(self, obs, actions, next_obs, info):
        """[(obs, actions, rewards, next_obs, mask)] for every map; obs are (K, n_joints + 1)."""
        out = []
        dx, dtheta = info["dx"], info["dtheta"]
        valid = ~info["rejected"] & ~info["at_limit"].any(axis=-1)
        reverse = "time_reversal" in self.names
        mirror = "mirror" in self.names
        all_seeds = np.ones(len(actions), dtype=bool)
        if reverse:  # (s', -a, r(-dx, -dtheta, theta_s), s)
            out.append(
                (next_obs, self.inverse[actions], self._reward(-dx, -dtheta, obs[:, self.theta]), obs, valid)
            )
        if mirror:  # (Ms, -a, r(dx, -dtheta, -theta_s'), Ms')
            m_obs, m_next = -obs, -next_obs
            out.append(
                (
                    m_obs,
                    self.inverse[actions],
                    self._reward(dx, -dtheta, m_next[:, self.theta]),
                    m_next,
                    all_seeds,
                )
            )
        if reverse and mirror:  # mirror of the reversed transition: (Ms', a, r(-dx, dtheta, -theta_s), Ms)
            out.append((-next_obs, actions, self._reward(-dx, dtheta, -obs[:, self.theta]), -obs, valid))
        for phi in self.shifts:  # the same motion from another heading
            rotated_dx = dx * np.cos(phi) - info["dy"] * np.sin(phi)
            o, o2 = self._turned(obs, phi), self._turned(next_obs, phi)
            theta_new = wrap_angle(np.asarray(info["theta"], dtype=float) + phi)  # unrounded, as the env's
            out.append((o, actions, self._reward(rotated_dx, dtheta, theta_new), o2, all_seeds))
        return out

    def _turned(self, obs: np.ndarray, phi: float) -> np.ndarray:
        """obs (K, n_joints + 1 [+ pending]) at heading theta + phi (wrapped, as the env wraps it)."""
        out = np.array(obs, dtype=np.float32)
        out[:, self.theta] = wrap_angle(np.asarray(obs[:, self.theta], dtype=float) + phi)
        return out

    def _reward(self, dx, dtheta, theta_new):
        return self.scale * self.reward_fn(dx, dtheta, theta_new)
