"""The yardstick: Q* and V* of the task's own MDP, and the optimal policy's evaluation rollout.

A kinematic snake is SE(2)-invariant: one action's motion in the body frame depends on the joint state
alone. From the evaluation's start shape the discrete actions reach a small lattice of joint states
(`gaits.lattice`: 9 for the swimmer at t_interval 4, 8 for the wheeled robot at t_interval 2 with the
singularity guard, 81 at t_interval 1), so the §4.1 MDP seen from that start is (lattice state, theta)
with theta continuous. On a periodic grid of theta values (linear interpolation between grid points)
the discounted problem is a finite MDP, solved here exactly by policy iteration: the best that any
learner with this reward and gamma can do, up to the grid's interpolation error.

    from snake_dqn.analysis.oracle import optimal_q
    oracle = optimal_q(env_kwargs, gamma=0.99)     # env_kwargs as SnakeEnv takes them
    oracle.v_at(oracle.start_index, 0.0)           # V* of the evaluation start
    rollout = optimal_rollout(env_kwargs, 200.0)   # greedy_rollout's semantics, optimal actions
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from ..common.disk_cache import cache_key, cached_arrays, source_digest
from ..envs import RewardConfig, SnakeEnv, SnakeVectorEnv, sample_alpha
from ..envs.delay import HOLD, DelayedVectorEnv
from ..envs.rollout import rollout
from .gaits import lattice

#: theta grid points of the default solve: the interpolation error of V* is far below 1e-3 of it.
THETA_BINS = 2048
#: joint angles within this distance (rad) of a lattice point are that point.
ON_LATTICE = 1e-6
#: the source of the code a solve and a rollout run, read as this module is imported: the disk
#: cache's entries are keyed by it (snake_dqn.common.disk_cache)
_SOURCE = source_digest(("analysis", "envs", "robots"))


@dataclass(frozen=True)
class OptimalQ:
    """Q* of one task on (lattice state, theta grid, action), with what it was computed from."""

    states: np.ndarray  #: (S, n_joints) lattice joint states; states[start_index] is the start shape
    next_state: np.ndarray  #: (S, A) lattice index after each action
    motion: np.ndarray  #: (S, A, 3) body-frame (x, y, theta) motion of each action
    thetas: np.ndarray  #: (N,) the periodic grid, -pi + 2 pi j / N
    q: np.ndarray  #: (S, N, A) Q* on the grid
    gamma: float
    reward: RewardConfig
    start_index: int = 0

    @cached_property
    def v(self) -> np.ndarray:
        """(S, N) V* = max_a Q*."""
        return self.q.max(axis=-1)

    def state_index(self, alpha: np.ndarray) -> np.ndarray:
        """Lattice indices of joint states (..., n_joints); ValueError for one off the lattice."""
        alpha = np.asarray(alpha, dtype=float)
        distance = np.abs(alpha[..., None, :] - self.states).max(axis=-1)
        index = distance.argmin(axis=-1)
        if (np.take_along_axis(distance, index[..., None], -1) > ON_LATTICE).any():
            raise ValueError(f"joint state {alpha.tolist()} is not on the action lattice of this task")
        return index

    def _interpolate(self, table: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """table (S', N) at (index rows, theta) by periodic linear interpolation; theta any real."""
        n = len(self.thetas)
        position = (np.asarray(theta) + np.pi) * (n / (2 * np.pi))
        low = np.floor(position)
        weight = position - low
        low = low.astype(np.int64) % n
        return table[..., low] * (1 - weight) + table[..., (low + 1) % n] * weight

    def v_at(self, index: int, theta: float) -> float:
        """V*(lattice state `index`, theta)."""
        return float(self._interpolate(self.v[index], theta))

    def q_values(self, index: int, theta: float) -> np.ndarray:
        """Q*(s, theta, a) for every action at any theta: the exact one-step reward plus gamma times
        V* of the next state, interpolated (finer than interpolating Q* itself)."""
        rewards, next_theta = step_rewards(self.motion[index], self.reward, np.asarray([theta]))
        future = np.array(
            [self._interpolate(self.v[s], next_theta[0, a]) for a, s in enumerate(self.next_state[index])]
        )
        return rewards[0] + self.gamma * future

    def act(self, alpha: np.ndarray, theta: float) -> int:
        """The optimal action at joint state `alpha` (on the lattice) and heading theta."""
        return int(np.argmax(self.q_values(int(self.state_index(alpha)), theta)))


def step_rewards(motion: np.ndarray, reward: RewardConfig, thetas: np.ndarray):
    """Eqs. 8-10 for body-frame motions (A, 3) taken at headings thetas (N,): rewards (N, A) and the
    heading after each action (N, A)."""
    c, s = np.cos(thetas)[:, None], np.sin(thetas)[:, None]
    dx = c * motion[None, :, 0] - s * motion[None, :, 1]
    dtheta = np.broadcast_to(motion[None, :, 2], dx.shape)
    next_theta = thetas[:, None] + dtheta
    return reward(dx, dtheta, next_theta), next_theta


def _transition_matrix(next_state: np.ndarray, next_theta: np.ndarray, n: int):
    """Interpolation weights of every (s, theta_i, a) -> (s', theta'): indices and weights (S, N, A, 2)."""
    position = (next_theta + np.pi) * (n / (2 * np.pi))
    low = np.floor(position)
    weight = position - low
    low = low.astype(np.int64) % n
    target = next_state[:, None, :] * n  # (S, 1, A)
    columns = np.stack([target + low, target + (low + 1) % n], axis=-1)
    weights = np.stack([1 - weight, weight], axis=-1)
    return columns, weights


def _theta_mdp(next_state, motion, reward: RewardConfig, n_theta: int):
    """The lattice MDP on an N-point theta grid: the grid (N,), rewards (S, N, A), and each
    transition's two interpolation columns and weights (S, N, A, 2)."""
    thetas = -np.pi + 2 * np.pi * np.arange(n_theta) / n_theta
    rewards, next_theta = zip(*(step_rewards(motion[s], reward, thetas) for s in range(len(motion))))
    rewards, next_theta = np.stack(rewards), np.stack(next_theta)  # (S, N, A)
    columns, weights = _transition_matrix(next_state, next_theta, n_theta)
    return thetas, rewards, columns, weights


def _policy_iteration(rewards, columns, weights, gamma: float, policy: np.ndarray) -> np.ndarray:
    """Q* (S, N, A) by policy iteration from `policy` (S * N,): each policy evaluated exactly with a
    sparse solve, until the greedy policy no longer changes."""
    from scipy import sparse
    from scipy.sparse.linalg import spsolve

    n_actions = rewards.shape[-1]
    size = rewards.size // n_actions
    rows = np.arange(size)
    flat_rewards = rewards.reshape(size, n_actions)
    flat_columns, flat_weights = columns.reshape(size, n_actions, 2), weights.reshape(size, n_actions, 2)
    for _ in range(200):
        cols, wts = flat_columns[rows, policy], flat_weights[rows, policy]
        transition = sparse.csr_matrix((wts.ravel(), (np.repeat(rows, 2), cols.ravel())), shape=(size, size))
        v = spsolve(
            (sparse.identity(size, format="csc") - gamma * transition).tocsc(), flat_rewards[rows, policy]
        )
        q = rewards + gamma * (v[columns] * weights).sum(axis=-1)  # the backup of v
        flat_q = q.reshape(size, n_actions)
        improved = flat_q.argmax(axis=-1)
        # keep the current action on ties, so the iteration cannot cycle between equal policies
        current, best = flat_q[rows, policy], flat_q[rows, improved]
        improved = np.where(best > current + 1e-10 * np.maximum(1.0, np.abs(current)), improved, policy)
        if np.array_equal(improved, policy):
            return q
        policy = improved
    raise RuntimeError("policy iteration did not settle in 200 iterations")


#: the coarser theta grids, N/16 and N/4 points, whose optimal policies start the next grid's policy
#: iteration; a step that does not divide N, or that leaves fewer than 64 points, is left out
COARSE_STEPS = (16, 4)


def solve(
    next_state,
    motion,
    reward: RewardConfig,
    gamma: float,
    n_theta: int = THETA_BINS,
    coarse_steps=COARSE_STEPS,
):
    """Q* (S, N, A) of the lattice MDP on an N-point theta grid, by policy iteration (each policy
    evaluated exactly with a sparse solve; stops when the greedy policy no longer changes).

    The iteration on the N-point grid starts from the optimal policy of the grid N/4 points
    coarse, itself started from N/16's (each coarse point's action held over the finer points up to
    the next): only the start moves, so the result is the same grid's Q*, in about a quarter of the
    iterations on swimmer forward (22 solves of the 18,432-state system become 4 there, after 19
    and 4 far smaller ones on the coarser grids). The first grid starts from the greedy policy of
    the immediate reward; `coarse_steps=()` solves the N-point grid alone
    (experiments/bench_yardstick.py times both).
    scipy is imported in `_policy_iteration`, not with the module: a run whose yardstick comes from
    the disk cache never loads it (about 20 MB of a training run's memory)."""
    if gamma >= 1:
        raise ValueError(f"the discounted MDP needs gamma < 1, got {gamma!r}")
    if not all(isinstance(step, int) and step > 1 for step in coarse_steps):
        raise ValueError(f"coarse_steps must be integers above 1, got {coarse_steps!r}")
    steps = sorted(set(coarse_steps), reverse=True)  # the coarsest grid first
    grids = [n_theta // step for step in steps if n_theta % step == 0 and n_theta // step >= 64]
    q = None
    for n in [*grids, n_theta]:
        thetas, rewards, columns, weights = _theta_mdp(next_state, motion, reward, n)
        if q is None:
            policy = rewards.reshape(-1, rewards.shape[-1]).argmax(axis=-1)
        else:  # the coarser grid's greedy action at the grid point at or below each finer one
            held = q[:, (np.arange(n) * q.shape[1]) // n, :]
            policy = held.reshape(-1, held.shape[-1]).argmax(axis=-1)
        q = _policy_iteration(rewards, columns, weights, gamma, policy)
    return thetas, q


def solved(next_state, motion, reward: RewardConfig, gamma: float, n_theta: int = THETA_BINS):
    """`solve`'s (thetas, Q*), stored on disk once computed (snake_dqn.common.disk_cache): under a
    key of its inputs and of the source of the package's analysis, envs and robots code, so a stored
    result is the one `solve` returns now, to the bit. A sweep's jobs on one task solve it once."""
    if type(reward) is not RewardConfig:  # a reward of one's own: its code is not in the key
        return solve(next_state, motion, reward, gamma, n_theta)
    key = cache_key(
        _SOURCE,
        np.asarray(next_state),
        np.asarray(motion, dtype=float),
        repr(reward),
        float(gamma),
        int(n_theta),
    )
    thetas, q = cached_arrays("yardstick", key, lambda: solve(next_state, motion, reward, gamma, n_theta))
    return thetas, q


def _key(env_kwargs: dict) -> str:
    return json.dumps(env_kwargs, sort_keys=True, default=str)


@lru_cache(maxsize=64)
def _optimal_q(key: str, gamma: float, n_theta: int) -> OptimalQ:
    env = SnakeEnv(**json.loads(key))
    start = env.robot.start_shape()
    states, next_state, motion = lattice(env.robot, env.action_values, env.t_interval, start)
    thetas, q = solved(next_state, motion, env.reward_fn, gamma, n_theta)
    return OptimalQ(states, next_state, motion, thetas, q, float(gamma), env.reward_fn, 0)


def optimal_q(env_kwargs: dict, gamma: float = 0.99, n_theta: int = THETA_BINS) -> OptimalQ:
    """Q* of the task `env_kwargs` describes (SnakeEnv's keyword arguments, robot given by name), on the
    lattice reachable from the robot's start shape. Cached per settings within the process."""
    return _optimal_q(_key(env_kwargs), float(gamma), int(n_theta))


def optimal_rollout(
    env_kwargs: dict, duration: float, gamma: float = 0.99, start=None
) -> dict[str, np.ndarray]:
    """The optimal policy rolled out exactly as `evaluation.greedy_rollout` rolls out a network: from
    the start shape and theta = 0, for round(duration / t_interval) actions, through the real env.
    Returns the same arrays with a seed axis of length 1 (copies: cached per settings within the
    process, since every run of a sweep on the same task measures against the same rollout)."""
    start = None if start is None else tuple(float(a) for a in np.asarray(start).ravel())
    cached = _optimal_rollout(_key(env_kwargs), float(duration), float(gamma), start)
    return {name: array.copy() for name, array in cached.items()}


@lru_cache(maxsize=256)
def _optimal_q_from(key: str, gamma: float, n_theta: int, start: tuple) -> OptimalQ:
    """Q* on the lattice reachable from joint angles `start` (off the start shape's lattice)."""
    env = SnakeEnv(**json.loads(key))
    states, next_state, motion = lattice(env.robot, env.action_values, env.t_interval, np.array(start))
    thetas, q = solved(next_state, motion, env.reward_fn, gamma, n_theta)
    return OptimalQ(states, next_state, motion, thetas, q, float(gamma), env.reward_fn, 0)


@lru_cache(maxsize=1024)
def _optimal_rollout(key: str, duration: float, gamma: float, start) -> dict[str, np.ndarray]:
    """The rollout, stored on disk once computed (as `solved`: the key covers the task, the
    rollout's arguments and the source of the code that computes it)."""

    def compute():
        arrays = _rollout_optimal(key, duration, gamma, start)
        return [np.asarray(sorted(arrays), dtype=str)] + [arrays[name] for name in sorted(arrays)]

    digest = cache_key(_SOURCE, key, duration, gamma, start)
    stored = cached_arrays("optimal_rollout", digest, compute)
    return {str(name): array for name, array in zip(stored[0], stored[1:])}


def _rollout_optimal(key: str, duration: float, gamma: float, start) -> dict[str, np.ndarray]:
    env_kwargs = json.loads(key)
    oracle = optimal_q(env_kwargs, gamma)
    if start is not None:
        try:
            oracle.state_index(np.array(start))
        except ValueError:  # off the start shape's lattice: the MDP of the lattice reachable from it
            oracle = _optimal_q_from(key, float(gamma), THETA_BINS, start)

    def policy(obs: np.ndarray, env: SnakeVectorEnv) -> np.ndarray:
        return np.array([oracle.act(env.alpha[k], env.pose[k, 2]) for k in range(env.num_envs)])

    return rollout(policy, SnakeVectorEnv(1, max_episode_steps=None, **env_kwargs), duration, start)


def delayed_optimal_action(oracle: OptimalQ, alpha: np.ndarray, theta: float, pending) -> int:
    """The optimal action of the delay MDP (Katsikopoulos & Engelbrecht 2003; task.latency = k, the
    k pending actions observed) at joint state `alpha`, heading theta, with `pending` (oldest first,
    snake_dqn.envs.delay.HOLD for a slot that holds the joints still). The motion is deterministic,
    so the state at which the action chosen now will run is known: the pending actions carried
    through the lattice from (alpha, theta). With their rewards fixed by the pending actions,
    Q*_k((s, p), a) = sum_i<k gamma^i r_i + gamma^k Q*(s_k, theta_k, a), so the delay MDP's optimum
    is the undelayed Q*'s at the predicted state, exactly, with no larger solve."""
    index, theta = int(oracle.state_index(alpha)), float(theta)
    for action in np.asarray(pending, dtype=np.int64).ravel():
        if action == HOLD:  # the joints stay still: the body does not move
            continue
        theta += float(oracle.motion[index, action, 2])
        index = int(oracle.next_state[index, action])
    return int(np.argmax(oracle.q_values(index, theta)))


def delayed_optimal_rollout(
    env_kwargs: dict, duration: float, latency: int, gamma: float = 0.99
) -> dict[str, np.ndarray]:
    """The delay MDP's optimal policy (delayed_optimal_action) rolled out as
    `evaluation.greedy_rollout` rolls out a network trained with task.latency = `latency`: through
    the delayed env, from the start shape and theta 0, for round(duration / t_interval) actions.
    Its progress over the delay-free optimum's is the most any policy under that latency can reach in
    the evaluation (the first `latency` actions of an episode move nothing)."""
    oracle = optimal_q(env_kwargs, gamma)
    env = DelayedVectorEnv(SnakeVectorEnv(1, max_episode_steps=None, **env_kwargs), int(latency))

    def policy(obs: np.ndarray, env: DelayedVectorEnv) -> np.ndarray:
        return np.array(
            [
                delayed_optimal_action(oracle, env.alpha[k], env.pose[k, 2], env.pending[k])
                for k in range(env.num_envs)
            ]
        )

    return rollout(policy, env, duration)


def discounted_return(rewards: np.ndarray, gamma: float) -> float:
    return float(np.sum(np.asarray(rewards) * gamma ** np.arange(len(rewards))))


#: §5.1's seconds per action: the task whose optimum measures every learned gait of a robot.
PAPER_T_INTERVAL = {"wheeled": 2.0, "swimmer": 4.0}
#: Table 1's reward weights and discount.
PAPER_WEIGHTS = {"c1": 10.0, "c2": 10.0, "c3": 1.0}
PAPER_GAMMA = 0.99


def reference_kwargs(env_kwargs: dict) -> dict:
    """The paper's task for the same robot, actions and direction: §5.1's t_interval and Table 1's
    reward weights. A config may train on another t_interval or reward, but its gait is measured
    against this task's optimum (a user wants the fastest gait, not the best score of a changed task)."""
    out = dict(env_kwargs, **PAPER_WEIGHTS)
    if isinstance(out.get("robot"), str) and out["robot"] in PAPER_T_INTERVAL:
        out["t_interval"] = PAPER_T_INTERVAL[out["robot"]]
    return out


def task_progress(reward: RewardConfig, dx: float, dtheta: float) -> float:
    """Displacement in the task's direction: +-x (translation) or +-theta (rotation)."""
    return float(reward.progress(dx, dtheta))


class Yardstick:
    """What a run's evaluations are measured against: the optimal policy of the paper's task (§5.1's
    t_interval, Table 1's weights and gamma; its evaluation progress and steady rate) and Q* of the
    run's own MDP (its gamma, reward and t_interval; for eval/q_error)."""

    #: long rollouts for the steady-state rate: STEADY_SPANS evaluation durations after one of warm-up
    STEADY_SPANS = 10

    def __init__(self, env_kwargs: dict, gamma: float, duration: float, reward_scale: float = 1.0):
        self.env_kwargs, self.gamma, self.duration = dict(env_kwargs), float(gamma), float(duration)
        self.reference = reference_kwargs(env_kwargs)
        self.reward = SnakeEnv(**env_kwargs).reward_fn
        optimal = optimal_rollout(self.reference, duration, PAPER_GAMMA)
        self.optimal_progress = self.progress(optimal, 0)
        self.optimal_steady = self.steady_rate(
            optimal_rollout(self.reference, self.long_duration, PAPER_GAMMA)
        )[0]
        self._own = optimal_q(env_kwargs, gamma)
        self.reward_scale = float(reward_scale)

    @property
    def long_duration(self) -> float:
        return self.duration * (self.STEADY_SPANS + 1)

    def progress(self, rollout: dict, k: int) -> float:
        return task_progress(
            self.reward,
            rollout["x"][k, -1] - rollout["x"][k, 0],
            rollout["theta"][k, -1] - rollout["theta"][k, 0],
        )

    def fraction(self, progress: float) -> float:
        return progress / self.optimal_progress if self.optimal_progress > 0 else float("nan")

    def steady_rate(self, rollout: dict) -> np.ndarray:
        """Per seed: task progress per evaluation duration over a long rollout, the first duration
        (the way into the gait) and nothing after the last whole duration left out."""
        t = rollout["t"]
        first = int(np.searchsorted(t, self.duration - 1e-9))
        x, theta = rollout["x"], rollout["theta"]
        spans = (t[-1] - t[first]) / self.duration
        dx, dtheta = x[:, -1] - x[:, first], theta[:, -1] - theta[:, first]
        return np.asarray(self.reward.progress(dx, dtheta)) / spans

    def starts(self) -> np.ndarray:
        """(S, n_joints) every joint state of the paper's task's lattice: the starts `every_start`
        scores (the start shape among them)."""
        return optimal_q(self.reference, PAPER_GAMMA).states

    def off_lattice_starts(self, n: int) -> np.ndarray:
        """(n, n_joints) random joint states off the lattice (uniform over the joint box, outside the
        singularity margin), the same for every run of a task (a fixed generator)."""
        robot = SnakeEnv(**self.reference).robot
        rng = np.random.default_rng(0x5747)
        lattice_states, starts = self.starts(), []
        while len(starts) < n:
            alpha = sample_alpha(robot, rng)
            if np.abs(lattice_states - alpha).max(axis=1).min() > 1e-3:
                starts.append(alpha)
        return np.array(starts).reshape(n, robot.n_joints)

    def every_start(self, rollout_from, starts=None) -> dict[str, np.ndarray]:
        """The evaluation from every lattice joint state, theta 0, each scored against the optimal
        policy of the paper's task from that same start: `rollout_from(start)` rolls every seed out
        for the evaluation's duration. Returns per seed (K,) the smallest and the mean fraction, and
        the fractions (K, S) with the starts (S, n_joints) and their optimal progress (S,). A start
        from which the optimal policy makes no progress in the duration has no fraction (nan) and is
        left out of the min and the mean."""
        starts = self.starts() if starts is None else np.asarray(starts, dtype=float)
        optimal = np.array(
            [self.progress(optimal_rollout(self.reference, self.duration, PAPER_GAMMA, s), 0) for s in starts]
        )
        fractions = []
        for s, best in zip(starts, optimal):
            learned = rollout_from(s)
            seeds = range(learned["x"].shape[0])
            fractions.append([self.progress(learned, k) / best if best > 0 else np.nan for k in seeds])
        fractions = np.array(fractions).T
        with warnings.catch_warnings():  # a start from which the optimum makes no progress: left out
            warnings.simplefilter("ignore", RuntimeWarning)
            low, mean = np.nanmin(fractions, axis=1), np.nanmean(fractions, axis=1)
        return {
            "min": low,
            "mean": mean,
            "fractions": fractions,
            "starts": starts,
            "optimal_progress": optimal,
        }

    def q_error(self, network, n_theta: int = 64) -> np.ndarray:
        """Per seed: mean |Q - Q*| over the lattice states, n_theta headings and every action, with Q*
        of the run's own MDP (times reward_scale, as the stored rewards are). `network` is a
        snake_dqn.common.interfaces.QFunction."""
        own = self._own
        if network.expensive:  # costly to evaluate (a wide layer): fewer headings, same states
            n_theta = min(n_theta, 8)
        step = max(1, len(own.thetas) // n_theta)
        thetas = own.thetas[::step]
        states = np.repeat(own.states, len(thetas), axis=0)
        obs = np.concatenate([states, np.tile(thetas, len(own.states))[:, None]], axis=1)
        n_seeds = network.n_seeds
        if network.n_state == own.states.shape[1]:
            obs = states  # a network that does not observe theta
        q = network.all_q_values(np.broadcast_to(obs.astype(np.float32), (n_seeds, *obs.shape)))
        target = own.q[:, ::step, :].reshape(-1, own.q.shape[-1]) * self.reward_scale
        return np.abs(q - target).mean(axis=(1, 2))
