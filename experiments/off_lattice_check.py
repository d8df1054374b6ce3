"""The off-lattice yardstick against an independent computation, per task and random start.

    .venv/bin/python experiments/off_lattice_check.py [--out docs/results/robot_ready/off_lattice_check.md]

From a start off the lattice (`eval_off_lattice_starts`, `Yardstick.off_lattice_starts`) the package
scores a policy against the progress of the optimal policy of the paper's task (gamma 0.99, Table 1's
weights, §5.1's t_interval) on the joint states reachable from that start, rolled out through the env
for the evaluation's round(duration / t_interval) actions from theta 0 (`snake_dqn.analysis.oracle`:
`gaits.lattice`, policy iteration on a 2,048-point theta grid). Two computations that use none of it,
only the robot's exact step (`KinematicRobot.step`) and the task's reward (`RewardConfig`):

- `reachable`: the joint states reachable from the start, a breadth-first search of its own (each
  joint stops at its limit; a step that passes the singularity margin is rejected and stays put).
- The same quantity as the package's, `discounted_progress`: the discounted task solved on those
  states by modified policy iteration, exact on the joint states for a turn (its reward does not
  depend on the heading), on a 4,096-point theta grid for a translation; its greedy policy rolled out
  through SnakeEnv. It should agree with the package's figure.
- The most progress any sequence of the evaluation's actions makes from the start,
  `independent_optimum`: the ceiling of every policy, discounted or not. A turn's progress is the sum
  of its steps' dtheta whatever the heading, so this is a dynamic programme over the joint states.
  A translation's displacement, in the frame at the start, is m(s, a) + R(dtheta(s, a)) D' with D'
  the rest's displacement from the next joint state; progress is linear in it, so its maximum over
  all sequences is attained on the convex hull of the reachable displacements, and the hulls obey
  the same recursion: H_n(s) = hull of the union over a of m(s, a) + R(dtheta(s, a)) H_{n-1}(s').
  No theta grid, no discount. The maximising sequence is replayed through SnakeEnv and reaches the
  bound, so the maximum is attained, not only bounded. `masked`: the same maximum over the actions
  that move the joints (agent.mask_null_actions, as robot_ready's policies choose).

The package's reference can be no higher than the most progress (its rollout is one sequence of
actions); where it is lower, a fraction of it flatters the policy.
"""

from __future__ import annotations

import numpy as np

from snake_dqn.envs import SnakeEnv
from snake_dqn.robots import KinematicRobot

PAIRS = [
    f"{r}-{t}" for r in ("wheeled", "swimmer") for t in ("forward", "backward", "rotate_left", "rotate_right")
]
#: robot_ready's eval_off_lattice_starts (conf/experiment/robot_ready.yaml)
N_STARTS = 8
#: joint angles (rad) rounded to this many decimals name one reachable joint state
DECIMALS = 9


def reachable(robot: KinematicRobot, values: np.ndarray, t_interval: float, start: np.ndarray):
    """Every joint state reachable from `start` with the actions `values` (A, n_joints), each held
    t_interval seconds: states (S, n_joints) with the start first, the next state (S, A) and the
    body-frame motion (S, A, 3) of every action, by the exact step."""
    states = [np.asarray(start, dtype=float)]
    names = {tuple(np.round(states[0], DECIMALS))}
    index = {next(iter(names)): 0}
    nxt, motion = [], []
    i = 0
    while i < len(states):
        alpha = np.broadcast_to(states[i], values.shape)
        step = robot.step(np.zeros((len(values), 3)), alpha, values, t_interval)
        row = []
        for end in step.alpha:
            name = tuple(np.round(end, DECIMALS))
            if name not in index:
                index[name] = len(states)
                states.append(np.array(end))
            row.append(index[name])
        nxt.append(row)
        # a rejected step stays put: pose 0 and dtheta 0 already
        motion.append(np.column_stack([step.pose[:, 0], step.pose[:, 1], step.dtheta]))
        i += 1
    return np.array(states), np.array(nxt), np.array(motion)


def _allowed(nxt: np.ndarray, masked: bool) -> np.ndarray:
    """(S, A) the actions a policy may take: all, or with `masked` those that change the joint state
    (a null action leaves the joint state, and so the whole robot, where it is)."""
    own = np.arange(len(nxt))[:, None]
    return (nxt != own) if masked else np.ones(nxt.shape, bool)


def best_turn(nxt, motion, n: int, sign: float, masked: bool = False):
    """The most sign * theta progress in n actions from state 0, and an action sequence that makes
    it: V_k(s) = max_a sign dtheta(s, a) + V_{k-1}(s'), exact."""
    allowed = _allowed(nxt, masked)
    gain = np.where(allowed, sign * motion[..., 2], -np.inf)
    value, choice = np.zeros(len(nxt)), []
    for _ in range(n):
        q = gain + value[nxt]
        choice.append(q.argmax(axis=1))
        value = q.max(axis=1)
    actions, s = [], 0
    for k in reversed(range(n)):
        a = int(choice[k][s])
        actions.append(a)
        s = int(nxt[s, a])
    return float(value[0]), actions


def _hull(points: np.ndarray) -> np.ndarray:
    """Indices of the convex hull's vertices of points (P, 2) (Andrew's monotone chain; collinear
    and duplicate points dropped)."""
    order = np.lexsort((points[:, 1], points[:, 0]))
    if len(order) <= 2:
        return order
    p = points[order].tolist()

    def chain(indices):
        out = []
        for j in indices:
            while len(out) >= 2:
                (ax, ay), (bx, by), (cx, cy) = p[out[-2]], p[out[-1]], p[j]
                if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 1e-12:
                    break
                out.pop()
            out.append(j)
        return out

    lower = chain(range(len(p)))
    upper = chain(reversed(range(len(p))))
    return order[np.array(lower[:-1] + upper[:-1] or [0])]


def best_translation(nxt, motion, n: int, sign: float, masked: bool = False):
    """The most sign * x progress in n actions from state 0 at theta 0, and an action sequence that
    makes it: the convex hulls of the reachable displacements (module docstring), exact."""
    allowed = _allowed(nxt, masked)
    n_states, n_actions = nxt.shape
    hulls = [np.zeros((1, 2)) for _ in range(n_states)]  # H_0: no displacement
    back = []  # per level and state: (action, vertex of the next state's previous hull) per vertex
    c, s = np.cos(motion[..., 2]), np.sin(motion[..., 2])
    for _ in range(n):
        new, links = [], []
        for i in range(n_states):
            pts, tags = [], []
            for a in np.flatnonzero(allowed[i]):
                h = hulls[nxt[i, a]]
                rotated = np.column_stack(
                    [c[i, a] * h[:, 0] - s[i, a] * h[:, 1], s[i, a] * h[:, 0] + c[i, a] * h[:, 1]]
                )
                pts.append(motion[i, a, :2] + rotated)
                tags.append(np.column_stack([np.full(len(h), a), np.arange(len(h))]))
            pts, tags = np.concatenate(pts), np.concatenate(tags)
            keep = _hull(pts)
            new.append(pts[keep])
            links.append(tags[keep])
        hulls = new
        back.append(links)
    best = int(np.argmax(sign * hulls[0][:, 0]))
    value = float(sign * hulls[0][best, 0])
    actions, state, vertex = [], 0, best
    for k in reversed(range(n)):
        a, vertex = (int(v) for v in back[k][state][vertex])
        actions.append(a)
        state = int(nxt[state, a])
    return value, actions


#: theta grid points of the independent discounted solve (twice the package's THETA_BINS)
N_THETA = 4096
#: the solve stops when a greedy backup moves no value more than this (V* is then within 100 times it)
VI_TOLERANCE = 1e-8
#: policy sweeps between two greedy backups (modified policy iteration)
SWEEPS = 30


def discounted_values(nxt, motion, reward, gamma: float, n_theta: int = N_THETA):
    """V* of the discounted task on the reachable joint states: exact on the joint states alone for a
    turn (its reward does not depend on the heading), else on a periodic grid of n_theta headings with
    linear interpolation (a heading shift is the same for every grid point, so one action's backup
    is two shifted copies of V). Modified policy iteration from V = 0 until a greedy backup moves no
    value more than VI_TOLERANCE. Returns the grid (N,)
    and V (S, N) (N = 1 for a turn)."""
    n_states, n_actions = nxt.shape
    grid = np.zeros(1) if reward.rotation else -np.pi + 2 * np.pi * np.arange(n_theta) / n_theta
    n = len(grid)
    c, s = np.cos(grid)[None, None, :], np.sin(grid)[None, None, :]
    dx = c * motion[..., 0, None] - s * motion[..., 1, None]  # (S, A, N)
    dtheta = np.broadcast_to(motion[..., 2, None], dx.shape)
    r = reward(dx, dtheta, grid[None, None, :] + dtheta)
    shift = motion[..., 2] * n / (2 * np.pi) if n > 1 else np.zeros(nxt.shape)
    low = np.floor(shift).astype(np.int64)
    w = (shift - low)[..., None]
    cols = (np.arange(n)[None, None, :] + low[..., None]) % n
    value = np.zeros((n_states, n))
    rows = np.arange(n_states)[:, None]
    for _ in range(10_000):  # modified policy iteration: a greedy backup, then sweeps of its policy
        future = value[nxt]  # (S, A, N) V of the next joint state, still at the grid headings
        ahead = (
            np.take_along_axis(future, cols, -1) * (1 - w)
            + np.take_along_axis(future, (cols + 1) % n, -1) * w
        )
        q = r + gamma * ahead
        policy = q.argmax(axis=1)  # (S, N)
        new = np.take_along_axis(q, policy[:, None, :], 1)[:, 0]
        if np.abs(new - value).max() < VI_TOLERANCE:  # Bellman residual: V within it / (1 - gamma)
            return grid, new
        value = new
        p_next = nxt[rows, policy]
        p_cols = np.take_along_axis(cols, policy[:, None, :], 1)[:, 0]
        p_w = np.take_along_axis(np.broadcast_to(w, r.shape), policy[:, None, :], 1)[:, 0]
        p_r = np.take_along_axis(r, policy[:, None, :], 1)[:, 0]
        for _ in range(SWEEPS):
            value = p_r + gamma * (value[p_next, p_cols] * (1 - p_w) + value[p_next, (p_cols + 1) % n] * p_w)
    raise RuntimeError("value iteration did not converge")


def discounted_progress(
    env_kwargs: dict, duration: float, start, gamma: float, n_theta: int = N_THETA
) -> float:
    """The progress of the discounted task's optimal policy (`discounted_values`, greedy with the exact
    one-step reward at the exact heading and V interpolated) rolled out through SnakeEnv for
    round(duration / t_interval) actions from joint angles `start`, theta 0: the quantity the
    package's yardstick reports, computed without it."""
    env = SnakeEnv(**env_kwargs)
    reward = env.reward_fn
    n_steps = max(1, int(round(duration / env.t_interval)))
    start = np.asarray(start, dtype=float)
    states, nxt, motion = reachable(env.robot, env.action_values, env.t_interval, start)
    grid, value = discounted_values(nxt, motion, reward, gamma, n_theta)
    env.reset(options={"alpha": start, "theta": 0.0})
    state, n = 0, len(grid)
    for _ in range(n_steps):
        theta = env.pose[2]
        m = motion[state]
        dx = np.cos(theta) * m[:, 0] - np.sin(theta) * m[:, 1]
        after = theta + m[:, 2]
        if n > 1:
            position = (after + np.pi) * n / (2 * np.pi)
            low = np.floor(position)
            frac = position - low
            low = low.astype(np.int64) % n
            ahead = value[nxt[state], low] * (1 - frac) + value[nxt[state], (low + 1) % n] * frac
        else:
            ahead = value[nxt[state], 0]
        action = int(np.argmax(reward(dx, m[:, 2], after) + gamma * ahead))
        env.step(action)
        state = int(nxt[state, action])
        assert np.abs(env.alpha - states[state]).max() < 1e-6, "the env left the reachable joint states"
    return float(reward.progress(env.pose[0], env.theta_unwrapped))


def replay(env_kwargs: dict, start: np.ndarray, actions) -> float:
    """The task progress of `actions` from joint angles `start`, theta 0, through SnakeEnv."""
    env = SnakeEnv(**env_kwargs)
    env.reset(options={"alpha": np.asarray(start, dtype=float), "theta": 0.0})
    for a in actions:
        env.step(int(a))
    return float(env.reward_fn.progress(env.pose[0], env.theta_unwrapped))


def independent_optimum(env_kwargs: dict, duration: float, start, masked: bool = False):
    """The most task progress any sequence of round(duration / t_interval) actions makes from joint
    angles `start` at theta 0 (the evaluation's rollout), its action sequence, and the sequence's
    progress replayed through SnakeEnv."""
    env = SnakeEnv(**env_kwargs)
    n = max(1, int(round(duration / env.t_interval)))
    _, nxt, motion = reachable(env.robot, env.action_values, env.t_interval, np.asarray(start, dtype=float))
    rotation = env.reward_fn.rotation
    sign = float(env.reward_fn.progress(1.0, 1.0))
    solve = best_turn if rotation else best_translation
    value, actions = solve(nxt, motion, n, sign, masked)
    return value, actions, replay(env_kwargs, start, actions)


def comparison(pair: str, n_starts: int = N_STARTS, starts=None) -> list[dict]:
    """Per off-lattice start of +ready=`pair` (robot_ready's job; its reference task is reliable's
    too): the package's reference progress (the yardstick's optimal rollout from that start), the
    same quantity computed independently (`discounted_progress`), and the most progress any action
    sequence makes (`independent_optimum`), over all actions and over those that move the joints."""
    from snake_dqn.analysis.oracle import PAPER_GAMMA, Yardstick, optimal_rollout
    from snake_dqn.run.config import compose_train_config, env_kwargs

    cfg = compose_train_config([f"+ready={pair}"])
    duration = float(cfg.task.eval_duration)
    stick = Yardstick(env_kwargs(cfg), float(cfg.agent.gamma), duration)
    starts = stick.off_lattice_starts(n_starts) if starts is None else np.asarray(starts, dtype=float)
    rows = []
    for start in starts:
        row = {"start": start, "actions": int(round(duration / stick.reference["t_interval"]))}
        row["package"] = stick.progress(optimal_rollout(stick.reference, duration, PAPER_GAMMA, start), 0)
        row["discounted"] = discounted_progress(stick.reference, duration, start, PAPER_GAMMA)
        row["most"], _, row["most_replay"] = independent_optimum(stick.reference, duration, start)
        row["masked"], _, row["masked_replay"] = independent_optimum(stick.reference, duration, start, True)
        rows.append(row)
    return rows


def tables() -> tuple[str, str]:
    """The per-task summary and the per-start table."""
    lines = [
        "| robot | task | start | actions | package's reference | independent, same definition | ratio "
        "| most progress in those actions | reference / most | most, moving actions only |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    summary = [
        "| robot | task | starts | package's reference / independent, same definition "
        "| reference / most progress | most with moving actions only / most |",
        "|---|---|---:|---|---|---|",
    ]
    for pair in PAIRS:
        robot, task = pair.split("-", 1)
        rows = comparison(pair)
        for r in rows:
            for key in ("most", "masked"):  # the bound is attained: its sequence replays to it
                assert abs(r[key] - r[f"{key}_replay"]) <= 1e-9 * max(1.0, abs(r[key])), (pair, r)
            angles = ", ".join(f"{a:.3f}" for a in r["start"])
            lines.append(
                f"| {robot} | {task} | ({angles}) | {r['actions']} | {r['package']:.4f} "
                f"| {r['discounted']:.4f} "
                f"| {r['package'] / r['discounted']:.4f} | {r['most']:.4f} | {r['package'] / r['most']:.3f} "
                f"| {r['masked']:.4f} |"
            )

        def span(values, digits):
            low, high = min(values), max(values)
            return (
                f"{low:.{digits}f}"
                if f"{low:.{digits}f}" == f"{high:.{digits}f}"
                else (f"{low:.{digits}f}-{high:.{digits}f}")
            )

        summary.append(
            f"| {robot} | {task} | {len(rows)} | {span([r['package'] / r['discounted'] for r in rows], 4)} "
            f"| {span([r['package'] / r['most'] for r in rows], 3)} "
            f"| {span([r['masked'] / r['most'] for r in rows], 3)} |"
        )
    return "\n".join(summary) + "\n", "\n".join(lines) + "\n"


def report() -> str:
    summary, per_start = tables()
    return (
        "# The off-lattice yardstick against an independent computation\n\n"
        "Per task of +experiment=robot_ready, over its 8 random starts off the lattice "
        "(eval_off_lattice_starts: 8), theta 0: the package's reference progress (the paper's task's "
        "optimal policy on the joint states reachable from the start, rolled out for the evaluation's "
        "actions) over the same quantity solved without snake_dqn.analysis.oracle; over the most "
        "progress any sequence of those actions makes from the start (exact, its sequence replayed "
        "through the env); and that most over the actions that move the joints only against all "
        "(experiments/off_lattice_check.py; range over the starts):\n\n"
        + summary
        + "\n## Per start\n\n"
        + per_start
    )


def main() -> None:
    from snake_dqn.common.files import table_command

    table_command(__doc__, report)


if __name__ == "__main__":
    main()
