"""Periodic gaits: the loop of a rollout, its geometry (Eq. 6), and the best gait the agent could learn.

A gait here is a cycle of discrete actions that brings the joints back to where they started. The
motion of one cycle is a group element g = (x, y, theta) in the body frame at the cycle's start;
repeating it n times gives g^n.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..envs import RewardConfig, action_grid
from ..robots import KinematicRobot, se2_compose
from ..robots.geometry import loop_integral, signed_area

#: Joint angles closer than this (rad) are the same lattice point / the same state of a rollout.
SAME_SHAPE = 1e-7


def se2_power(g: np.ndarray, n: float) -> np.ndarray:
    """g^n for SE(2) elements (..., 3), n >= 0 whole (or any real n: the flow of the same screw)."""
    g = np.asarray(g, dtype=float)
    theta = g[..., 2]
    small = np.abs(theta) < 1e-12
    safe = np.where(small, 1.0, theta)
    # t_n = (I - R(n theta)) (I - R(theta))^-1 t; in complex form t_n = t (1 - e^{i n th}) / (1 - e^{i th}).
    t = g[..., 0] + 1j * g[..., 1]
    factor = np.where(small, n, (1 - np.exp(1j * n * safe)) / (1 - np.exp(1j * safe)))
    tn = t * factor
    return np.stack([tn.real, tn.imag, n * theta], axis=-1)


def find_cycle(alphas: np.ndarray, actions: np.ndarray) -> tuple[int, int] | None:
    """(start, period) of the loop a rollout settles into, or None if its second half never repeats.

    `alphas` (n + 1, n_joints) are the joint angles after each action, `actions` (n + 1,) the action
    taken to reach them. The period is the smallest p with the joint angles and actions of the second
    half p-periodic; start is the earliest index from which that holds."""
    alphas, actions = np.asarray(alphas), np.asarray(actions)
    n = len(alphas)
    half = n // 2

    def same(i, j):
        return actions[i] == actions[j] and np.all(np.abs(alphas[i] - alphas[j]) < SAME_SHAPE)

    for period in range(1, (n - half) // 2 + 1):
        if all(same(i, i - period) for i in range(half + period, n)):
            start = half
            while start > 1 and same(start - 1 + period, start - 1):
                start -= 1
            return start, period
    return None


def joint_loop(
    robot: KinematicRobot, alpha: np.ndarray, velocities: np.ndarray, t_interval: float
) -> np.ndarray:
    """Vertices of the closed joint-space polygon traced by the actions `velocities` from `alpha`,
    including the corners where a joint reaches its limit mid-action."""
    vertices = []
    for velocity in velocities:
        path = robot.joint_path(alpha, velocity, t_interval)
        vertices.extend(path.start[path.duration > 0])
        alpha = path.end[-1]
    return np.array(vertices)


def cycle_motion(robot: KinematicRobot, alpha: np.ndarray, velocities: np.ndarray, t_interval: float):
    """The body-frame motion (x, y, theta) of one pass through the actions, and the end joint angles."""
    pose = np.zeros(3)
    for velocity in velocities:
        result = robot.step(pose, alpha, velocity, t_interval)
        pose = np.array([result.pose[0], result.pose[1], pose[2] + result.dtheta])  # theta unwrapped
        alpha = result.alpha
    return pose, alpha


@dataclass
class CycleGeometry:
    """One gait cycle against the geometric prediction of Eq. 6."""

    period: int  #: actions per cycle
    motion: np.ndarray  #: simulated (x, y, theta) per cycle, body frame at the cycle's start
    stokes: np.ndarray  #: -(area integral of dA) over the enclosed region, (x, y, theta)
    direction: str  #: "ccw", "cw" or "none" (no enclosed area), for two-joint robots
    area: float  #: signed area of the loop in the joint plane (rad^2)


def cycle_geometry(robot: KinematicRobot, alpha: np.ndarray, velocities: np.ndarray, t_interval: float):
    """Simulated motion of one cycle beside its Stokes estimate -(integral of dA) = -(loop integral of A)."""
    motion, end = cycle_motion(robot, alpha, velocities, t_interval)
    if np.any(np.abs(end - alpha) > SAME_SHAPE):
        raise ValueError(f"the actions do not close a loop: start {alpha!r}, end {end!r}")
    vertices = joint_loop(robot, alpha, velocities, t_interval)
    stokes = -loop_integral(robot, vertices) if len(vertices) > 1 else np.zeros(3)
    area = float(signed_area(vertices)) if robot.n_joints == 2 and len(vertices) > 2 else 0.0
    direction = "none" if abs(area) < 1e-9 else ("ccw" if area > 0 else "cw")
    return CycleGeometry(len(velocities), motion, stokes, direction, area)


@dataclass
class Gait:
    """A periodic gait on the action lattice, scored as the evaluation would score it."""

    start: np.ndarray  #: joint angles where the cycle starts
    actions: list[int]  #: action indices of one cycle
    velocities: np.ndarray  #: their joint velocities
    motion: np.ndarray  #: (x, y, theta) per cycle in the body frame at its start
    score: float  #: task displacement per second, repeated from theta = 0 over the evaluation duration
    extra: dict = field(default_factory=dict)


def lattice(robot: KinematicRobot, values: np.ndarray, t_interval: float, start: np.ndarray):
    """Every joint state reachable from `start` with the discrete actions, and each state's moves.

    Returns states (S, n_joints), next_state (S, A) indices, and motion (S, A, 3) in the body frame."""
    states, index = [np.asarray(start, dtype=float)], {}
    index[tuple(np.round(start / SAME_SHAPE).astype(np.int64))] = 0
    next_state, motion = [], []
    frontier = 0
    while frontier < len(states):
        batch = np.arange(frontier, len(states))
        frontier = len(states)
        alpha = np.array([states[i] for i in batch])
        result = robot.step(np.zeros(3), alpha[:, None, :], values[None, :, :], t_interval)
        for row, alpha_ends in enumerate(result.alpha):
            targets = []
            for end in alpha_ends:
                key = tuple(np.round(end / SAME_SHAPE).astype(np.int64))
                if key not in index:
                    index[key] = len(states)
                    states.append(end)
                targets.append(index[key])
            next_state.append(targets)
            motion.append(np.concatenate([result.pose[row, :, :2], result.dtheta[row, :, None]], axis=-1))
    return np.array(states), np.array(next_state), np.array(motion)


#: The most partial paths the cycle search may walk before it gives up (a few seconds of work).
MAX_SEARCH_PATHS = 2_000_000


def simple_cycles(next_state: np.ndarray, max_length: int, max_paths: int | None = None):
    """Every simple cycle (no state twice) of the move graph up to `max_length` actions, as
    (start state, action list); each cycle once, from its lowest-numbered state.

    The count grows like n_actions^max_length: past `max_paths` partial paths it stops with a
    ValueError rather than run for hours (a t_interval of 1 s makes an 81-state lattice); None is
    MAX_SEARCH_PATHS as it is at the call."""
    max_paths = MAX_SEARCH_PATHS if max_paths is None else max_paths
    n_states = len(next_state)
    moves = np.asarray(next_state).tolist()  # Python ints: the visited set is an unbounded bitmask
    cycles, walked = [], 0
    for first in range(n_states):
        stack = [(first, [], 1 << first)]
        while stack:
            node, actions, visited = stack.pop()
            walked += 1
            if walked > max_paths:
                raise ValueError(
                    f"max_length={max_length} on a lattice of {n_states} joint states needs more than "
                    f"{max_paths} partial paths; pass a smaller max_length"
                )
            for action, target in enumerate(moves[node]):
                if target == first and (actions or target == node):
                    cycles.append((first, actions + [action]))
                elif target > first and not visited >> target & 1 and len(actions) + 1 < max_length:
                    stack.append((target, actions + [action], visited | 1 << target))
    return cycles


def score_motion(
    motion: np.ndarray, reward: RewardConfig, cycle_seconds: float, duration: float
) -> np.ndarray:
    """Task displacement per second of a cycle repeated for `duration` seconds.

    Rotation: the cycle's turn per second. Translation: the world-x displacement (signed by the task)
    for the best heading theta0 at the cycle's start within Eq. 9's band |theta| <= pi/4, since the
    proximal frame's heading at the start of a loop is set by how the loop was entered, and a turning
    cycle drifts round a circle and scores little over a long `duration`."""
    repeated = se2_power(motion, duration / cycle_seconds)
    if reward.rotation:
        return reward.progress(0.0, repeated[..., 2]) / duration
    sign = reward.progress(1.0, 0.0)
    a, b = sign * repeated[..., 0], sign * repeated[..., 1]  # world x = a cos(theta0) - b sin(theta0)
    free = np.arctan2(-b, a)
    band = np.pi / 4
    best = np.where(
        np.abs(free) <= band,
        np.hypot(a, b),
        np.maximum(a * np.cos(band) - b * np.sin(band), a * np.cos(band) + b * np.sin(band)),
    )
    return best / duration


def best_gait(
    robot: KinematicRobot,
    task: str = "forward",
    t_interval: float = 4.0,
    a_max: float = np.pi / 8,
    a_interval: float = np.pi / 8,
    start: np.ndarray | None = None,
    max_length: int | None = None,
    duration: float | None = None,
) -> tuple[Gait, list[Gait]]:
    """The best periodic gait available to the agent: exhaustive search over simple action cycles.

    The joint states reachable from `start` (default: robot.start_shape()) with the discrete actions
    form a finite lattice; every closed walk on it splits into simple cycles, and a walk's mean
    displacement per second cannot beat the best of its simple cycles when displacement adds up
    along the walk (exact for rotation, and for translation while the cycles do not turn), so the
    simple cycles up to the lattice's size (`max_length`, default min(states, 10)) are searched.
    Each is scored as the evaluation scores a learned gait: repeated from theta = 0 for `duration`
    seconds (default 200 translation, 400 rotation), task displacement per second.
    Returns the best gait and every cycle of length 2 with zero net motion (the back-and-forth
    oscillations that go nowhere)."""
    reward = RewardConfig(task)
    values = action_grid(robot.n_joints, a_max, a_interval)
    start = robot.start_shape() if start is None else np.asarray(start, dtype=float)
    duration = (400.0 if reward.rotation else 200.0) if duration is None else float(duration)
    states, next_state, motion = lattice(robot, values, t_interval, start)
    max_length = min(len(states), 10) if max_length is None else int(max_length)
    best, oscillations = None, []
    cycles = simple_cycles(next_state, max_length)
    for length in sorted({len(actions) for _, actions in cycles}):
        first = np.array([f for f, actions in cycles if len(actions) == length])
        actions = np.array([a for _, a in cycles if len(a) == length])
        nodes = [first]  # nodes[k]: the state before the k-th action of each cycle
        for k in range(length - 1):
            nodes.append(next_state[nodes[-1], actions[:, k]])
        nodes = np.stack(nodes, axis=1)
        # Every phase of each loop: the heading at the loop's start changes what translation scores.
        for phase in range(length):
            order = (np.arange(length) + phase) % length
            g = np.zeros((len(first), 3))
            for k in order:
                g = se2_compose(g, motion[nodes[:, k], actions[:, k]])
            scores = score_motion(g, reward, length * t_interval, duration)
            top = int(np.argmax(scores))
            if best is None or scores[top] > best.score + 1e-12:
                chosen = actions[top, order].tolist()
                best = Gait(states[nodes[top, phase]], chosen, values[chosen], g[top], float(scores[top]))
            if phase == 0 and length == 2:
                still = np.all(np.abs(g) < 1e-9, axis=1) & (nodes[:, 0] != nodes[:, 1])
                oscillations += [
                    Gait(states[nodes[i, 0]], actions[i].tolist(), values[actions[i]], g[i], float(scores[i]))
                    for i in np.flatnonzero(still)
                ]
    return best, oscillations


def mean_step_reward(
    robot: KinematicRobot,
    reward: RewardConfig,
    alpha: np.ndarray,
    velocities: np.ndarray,
    t_interval: float,
    duration: float,
) -> float:
    """Mean per-step reward (Eqs. 8-10) of the actions repeated for `duration` seconds from theta = 0."""
    pose, total = np.zeros(3), 0.0
    n_steps = max(1, int(round(duration / t_interval)))
    for i in range(n_steps):
        result = robot.step(pose, alpha, velocities[i % len(velocities)], t_interval)
        total += float(reward(result.pose[0] - pose[0], result.dtheta, result.pose[2]))
        pose, alpha = result.pose, result.alpha
    return total / n_steps
