"""Navigation from learned primitives (the paper's §5: "combined ... by simply querying the
corresponding neural networks"): follow a course of waypoints by switching between the greedy
policies of a forward, a rotate_left and a rotate_right run.

    python -m snake_dqn.apps.navigate run_dirs=[FORWARD,ROTATE_LEFT,ROTATE_RIGHT] waypoints=[[30,0],[30,30]]
    python -m snake_dqn.apps.navigate run_dirs=[FORWARD,ROTATE_LEFT,ROTATE_RIGHT] out=DIR [courses=50]

The first form follows the given course and prints the result as JSON; the second measures `courses`
random courses of 5 waypoints and writes DIR/navigate.md, courses.csv and navigate_courses.png.

The switching rule, decided before every action from the reference frame's pose (x, y, theta) and
the direction phi from (x, y) to the current waypoint:
  * Forward runs the forward policy in a fixed frame of heading `frame`: it sees the observation
    (alpha, wrap(theta - frame)). The robots are SE(2)-invariant, so a gait that moves along world x
    in the frame of heading 0 moves along `frame` in that frame, swings and all.
  * When phi leaves that frame by more than `tolerance` (default 0.6 rad), turn: rotate_left or
    rotate_right, whichever turns the gait's mean direction toward phi by the shorter way, kept
    until the hand-over.
  * Hand over back to forward only at a joint state of the forward gait's own cycle (from its greedy
    rollout), choosing the frame in which the heading now is the gait's heading at that point of its
    cycle, and only when that frame lies within `settle` (default 0.25 rad) of phi: the gait then
    goes on exactly as its own cycle (from other joint states, or other headings in its frame, a
    greedy policy can sit in a cycle that goes nowhere). After a full turn without one, hand over
    in the frame of phi.
  * Every primitive acts greedily among the actions that move the joints (an action pinned at a joint
    limit or rejected by the singularity guard changes nothing and would repeat forever).
  * A waypoint is reached within `reach` of it (default one body length: n_links x link_length);
    then the next. A course fails when its action budget runs out: by default 4x the actions the
    forward policy's own speed needs for the straight-line course, plus a half turn per waypoint at
    the rotation policies' own rate (at most MAX_BUDGET actions).
Each primitive's policy is one seed of its run: the seed with the highest steady_fraction in its
metrics.json (the rate its gait keeps up over a long rollout), or the one asked for.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..common.errors import UsageError
from ..common.files import atomic_write, write_csv, write_json
from ..common.statistics import wilson_interval
from ..envs import SnakeEnv
from ..robots import StepMemo, wrap_angle
from ..run.checkpoint import Policy, load_policy
from .cli import parse_key_values, run_command

PRIMITIVES = ("forward", "rotate_left", "rotate_right")
#: the evaluation durations of §5.1 (conf/task/): 200 s translation, 400 s rotation
EVAL_SECONDS = {"forward": 200.0, "rotation": 400.0}
#: the largest default action budget of a course (a primitive that hardly moves would ask for more)
MAX_BUDGET = 20_000
#: what the primitives must share (they drive one robot with one action set)
SHARED_KEYS = ("robot", "robot_kwargs", "t_interval", "a_max", "a_interval")


class NavigationError(UsageError):
    """Bad navigation input: one line naming the key and the value."""


@dataclass
class Primitives:
    forward: Policy
    rotate_left: Policy
    rotate_right: Policy

    def __post_init__(self):
        for name in PRIMITIVES:
            task = getattr(self, name).env_kwargs["task"]
            if task != name:
                raise NavigationError(f"the {name} primitive is a {task!r} run")
        first = self.forward.env_kwargs
        for name in PRIMITIVES[1:]:
            other = getattr(self, name).env_kwargs
            for key in SHARED_KEYS:
                if other.get(key) != first.get(key):
                    raise NavigationError(
                        f"{name} has {key}={other.get(key)!r} but forward has {first.get(key)!r}"
                    )
        self.env = SnakeEnv(**first)
        self.robot = self.env.robot
        self.body_length = self.robot.n_links * self.robot.link_length


def best_seed(run_dir: str | Path) -> int | None:
    """The run's seed whose gait keeps up the highest rate over a long rollout (metrics.json's
    steady_fraction: a primitive runs far longer than the evaluation's 200 s); None if none is
    recorded."""
    best, best_value = None, -math.inf
    for path in sorted(Path(run_dir).glob("seed_*/metrics.json")):
        try:
            metrics = json.loads(path.read_text())
            value, seed = float(metrics["eval"]["steady_fraction"]), int(metrics["seed"])
        except (ValueError, KeyError, TypeError):
            continue
        if value > best_value:
            best, best_value = seed, value
    return best


def load_primitives(run_dirs, seeds=None) -> Primitives:
    """Primitives from three run directories (forward, rotate_left, rotate_right)."""
    run_dirs = list(run_dirs)
    if len(run_dirs) != 3:
        raise NavigationError(f"run_dirs={run_dirs!r} must list 3 runs: {', '.join(PRIMITIVES)}")
    seeds = [None] * 3 if seeds is None else list(seeds)
    policies = []
    for run_dir, seed in zip(run_dirs, seeds):
        if not Path(run_dir).is_dir():
            raise NavigationError(f"run_dirs: {str(run_dir)!r} is not a directory")
        policies.append(load_policy(run_dir, seed if seed is not None else best_seed(run_dir)))
    return Primitives(*policies)


def _observations(policy: Policy, alpha: np.ndarray, theta: np.ndarray) -> np.ndarray:
    if policy.env_kwargs.get("observe_theta", True):
        return np.column_stack([alpha, theta])
    return alpha


def shape_key(alpha: np.ndarray) -> bytes:
    """A joint state as a dictionary key: rounded to 1e-9 rad (a lattice state reached by another
    sum of the same steps, or a servo's command, is the same state), -0.0 read as 0.0."""
    return (np.round(np.asarray(alpha, dtype=float), 9) + 0.0).tobytes()


def _step_all(primitives: Primitives, memo, pose, alpha, actions):
    return memo.step(pose, alpha, primitives.env.action_values[actions], primitives.env.t_interval)


def _best_moving(policy: Policy, obs: np.ndarray, moves: np.ndarray) -> np.ndarray:
    """The policy's greedy action among those that move the joints: a deterministic policy whose
    argmax is an action that changes nothing would repeat it forever."""
    return np.where(moves, policy.q_values(obs), -np.inf).argmax(axis=1)


def primitive_rates(primitives: Primitives) -> dict:
    """Each primitive alone from the evaluation start for its evaluation duration: its speed (dx and
    dtheta per action) and, from the second half, its gait's cycle (joint state -> the headings it
    passes there) and mean heading."""
    memo, robot = StepMemo(primitives.robot), primitives.robot
    rates = {}
    for name in PRIMITIVES:
        policy = getattr(primitives, name)
        duration = EVAL_SECONDS["forward" if name == "forward" else "rotation"]
        actions = int(round(duration / primitives.env.t_interval))
        pose, alpha = np.zeros((1, 3)), robot.start_shape()[None].copy()
        theta_unwrapped, cycle, headings = 0.0, {}, []
        for i in range(actions):
            action = policy(_observations(policy, alpha, pose[:, 2]))
            result = _step_all(primitives, memo, pose, alpha, action)
            pose, alpha = result.pose, result.alpha
            theta_unwrapped += float(result.dtheta[0])
            if i >= actions // 2:  # the gait's own cycle, past its first strokes
                cycle.setdefault(shape_key(alpha[0]), []).append(float(pose[0, 2]))
                headings.append(float(pose[0, 2]))
        rates[name] = {
            "dx": float(pose[0, 0]) / actions,
            "dtheta": theta_unwrapped / actions,
            "cycle": cycle,
            "mean_heading": float(np.angle(np.exp(1j * np.array(headings)).mean())) if headings else 0.0,
        }
    return rates


@dataclass
class NavigationResult:
    success: np.ndarray  # (C,) every waypoint reached within the budget
    reached: np.ndarray  # (C,) waypoints reached
    steps: np.ndarray  # (C,) actions taken
    time: np.ndarray  # (C,) seconds
    path_length: np.ndarray  # (C,) distance travelled by the reference frame
    course_length: np.ndarray  # (C,) the straight-line course: start -> waypoint 1 -> ...
    turning_share: np.ndarray  # (C,) share of actions taken by the rotation primitives
    poses: np.ndarray  # (C, T + 1, 3) the reference frame's poses, after each action
    alphas: np.ndarray  # (C, T + 1, n_joints) the joint angles, after each action
    waypoints: np.ndarray  # (C, W, 2)

    @property
    def trails(self) -> np.ndarray:
        """(C, T + 1, 2) the reference frame's positions."""
        return self.poses[..., :2]


def _checked_waypoints(waypoints) -> np.ndarray:
    """(C, W, 2) finite waypoints (one course (W, 2) becomes C = 1), or a NavigationError."""
    waypoints = np.asarray(waypoints, dtype=float)
    if waypoints.ndim == 2:
        waypoints = waypoints[None]
    if waypoints.ndim != 3 or waypoints.shape[-1] != 2 or waypoints.shape[1] < 1:
        raise NavigationError(
            f"waypoints must be (courses, waypoints, 2) numbers, got shape {waypoints.shape}"
        )
    if not np.all(np.isfinite(waypoints)):
        raise NavigationError("waypoints must be finite numbers")
    return waypoints


def _check_rule(reach: float, tolerance: float, settle: float) -> None:
    for key, value in (("reach", reach), ("tolerance", tolerance), ("settle", settle)):
        if not (np.isfinite(value) and value > 0):
            raise NavigationError(f"{key}={value!r} is invalid: must be positive")
    if settle >= tolerance:
        raise NavigationError(f"settle={settle!r} must be below tolerance={tolerance!r}")


def _hand_over(headings, theta: float, phi: float, settle: float) -> float | None:
    """The forward gait's frame to hand over to, or None: at a joint state of the gait's cycle whose
    heading there, in a frame within `settle` of the waypoint's direction phi, is the current heading
    theta (the gait then continues as its own)."""
    frames = [wrap_angle(theta - h) for h in headings]
    close = [f for f in frames if abs(wrap_angle(f - phi)) <= settle]
    return close[0] if close else None


def _primitive_actions(primitives, alpha, theta, frame, turning, turn_right) -> np.ndarray:
    """Each course's action: the forward primitive in its frame, or the rotation it is turning with;
    every primitive chooses among the actions that move the joints (not pinned, not rejected)."""
    env = primitives.env
    moves = env.robot.moving_actions(alpha, env.action_values, env.t_interval)
    forward_obs = _observations(primitives.forward, alpha, wrap_angle(theta - frame))
    forward = _best_moving(primitives.forward, forward_obs, moves)
    left = _best_moving(primitives.rotate_left, _observations(primitives.rotate_left, alpha, theta), moves)
    right = _best_moving(primitives.rotate_right, _observations(primitives.rotate_right, alpha, theta), moves)
    return np.where(turning, np.where(turn_right, right, left), forward)


def _course_lengths(waypoints: np.ndarray) -> np.ndarray:
    """(C,) each course's straight-line length: from the origin through its waypoints."""
    legs = np.diff(np.concatenate([np.zeros((len(waypoints), 1, 2)), waypoints], axis=1), axis=1)
    return np.linalg.norm(legs, axis=-1).sum(axis=1)


def _step_budget(rates: dict, course_length: np.ndarray, n_wp: int, turn_rate: float) -> int:
    """Actions allowed per course: four times the longest course at the forward gait's speed plus a
    half turn per waypoint, at most MAX_BUDGET."""
    speed = max(rates["forward"]["dx"], 1e-9)
    budget = 4 * course_length.max() / speed + n_wp * math.pi / turn_rate
    return int(math.ceil(min(budget, MAX_BUDGET)))


def _steer(rule, pose, alpha, phi, active, turning, turn_right, frame, turned):
    """The switching rule for one step of every course: which turn (if any) each course is in, the
    frame forward runs in (updated in place) and the actions turned so far.

    Forward runs in a fixed frame; it turns when the waypoint's direction leaves that frame, and hands
    over at a joint state of the forward gait's cycle whose heading there, in a frame pointing at the
    waypoint, is the current heading: the gait then continues as its own."""
    forward, tolerance, settle, turn_rate = rule
    cycle = forward["cycle"]  # joint state -> headings of the forward gait's own cycle there
    start = ~turning & (np.abs(wrap_angle(phi - frame)) > tolerance)
    aim = wrap_angle(phi - (pose[:, 2] - forward["mean_heading"]))  # how far the gait's direction must turn
    turn_right = np.where(start, aim < 0, turn_right)
    turned = np.where(start, 0, turned + turning)
    turning = turning | start
    for i in np.flatnonzero(turning & active):
        handed = _hand_over(cycle.get(shape_key(alpha[i]), ()), pose[i, 2], phi[i], settle)
        if handed is not None or turned[i] * turn_rate > 2 * np.pi + 1.0:  # or after a full turn
            turning[i] = False
            frame[i] = phi[i] if handed is None else handed
    return turning, turn_right, turned


def _stepper(primitives: Primitives, courses: int, physics: dict | None):
    """The kinematic step (remembered per joint state and action), or MuJoCo's robots (`physics`:
    their parameters; snake_dqn.physics.env.MujocoSteps)."""
    if physics is None:
        return StepMemo(primitives.robot)
    from ..physics.env import MujocoSteps

    return MujocoSteps(primitives.robot, courses, physics)


def navigate(
    primitives: Primitives,
    waypoints,
    reach: float | None = None,
    tolerance: float = 0.6,
    settle: float = 0.25,
    max_steps: int | None = None,
    physics: dict | None = None,
) -> NavigationResult:
    """Follow C courses of W waypoints (C, W, 2) at once, every course from the evaluation start
    (the robot's start shape at the origin, heading 0), by the module's switching rule. With
    `physics` (a dict of the robot's MuJoCo parameters, {} for the defaults) every course runs on a
    simulated robot (snake_dqn.physics.env.MujocoSteps: the pose measured, the joints as commanded)
    instead of the kinematic model; the rule and its primitives are the same."""
    waypoints = _checked_waypoints(waypoints)
    reach = primitives.body_length if reach is None else float(reach)
    _check_rule(reach, tolerance, settle)
    rates = primitive_rates(primitives)
    course, n_wp = len(waypoints), waypoints.shape[1]
    course_length = _course_lengths(waypoints)
    turn_rate = max(min(abs(rates["rotate_left"]["dtheta"]), abs(rates["rotate_right"]["dtheta"])), 1e-9)
    max_steps = _step_budget(rates, course_length, n_wp, turn_rate) if max_steps is None else max_steps
    rule = (rates["forward"], tolerance, settle, turn_rate)

    memo = _stepper(primitives, course, physics)
    pose, alpha = np.zeros((course, 3)), np.tile(primitives.robot.start_shape(), (course, 1))
    target, steps, turns, turned = (np.zeros(course, int) for _ in range(4))
    done, path = np.zeros(course, bool), np.zeros(course)
    # The evaluation start is the forward gait's own start: go forward in the frame of heading 0.
    turning, turn_right, frame = np.zeros(course, bool), np.zeros(course, bool), np.zeros(course)
    poses, alphas, rows = [pose.copy()], [alpha.copy()], np.arange(course)
    for _ in range(max_steps):
        active = ~done
        if not active.any():
            break
        goal = waypoints[rows, np.minimum(target, n_wp - 1)]
        phi = np.arctan2(goal[:, 1] - pose[:, 1], goal[:, 0] - pose[:, 0])
        turning, turn_right, turned = _steer(
            rule, pose, alpha, phi, active, turning, turn_right, frame, turned
        )
        actions = _primitive_actions(primitives, alpha, pose[:, 2], frame, turning, turn_right)
        result = _step_all(primitives, memo, pose, alpha, actions)
        path += np.where(active, np.linalg.norm(result.pose[:, :2] - pose[:, :2], axis=1), 0.0)
        pose = np.where(active[:, None], result.pose, pose)
        alpha = np.where(active[:, None], result.alpha, alpha)
        steps += active
        turns += active & turning
        reached = active & (np.linalg.norm(goal - pose[:, :2], axis=1) <= reach)
        target += reached
        done |= target >= n_wp
        poses.append(pose.copy())
        alphas.append(alpha.copy())
    time, share = steps * primitives.env.t_interval, turns / np.maximum(steps, 1)
    trail, joints = np.stack(poses, axis=1), np.stack(alphas, axis=1)
    return NavigationResult(done, target, steps, time, path, course_length, share, trail, joints, waypoints)


def random_courses(n_courses: int, body_length: float, seed: int = 0, n_waypoints: int = 5) -> np.ndarray:
    """Courses from the origin: each leg 2-4 body lengths long in a uniformly random direction."""
    rng = np.random.default_rng(seed)
    length = rng.uniform(2.0, 4.0, size=(n_courses, n_waypoints)) * body_length
    angle = rng.uniform(-np.pi, np.pi, size=(n_courses, n_waypoints))
    legs = np.stack([length * np.cos(angle), length * np.sin(angle)], axis=-1)
    return np.cumsum(legs, axis=1)


# ------------------------------------------------------------------------------------- the study


def summary(result: NavigationResult) -> dict:
    ok = result.success
    n, wins = len(ok), int(ok.sum())
    low, high = wilson_interval(wins, n)
    ratio = result.path_length[ok] / result.course_length[ok]

    def quartiles(values):
        return [float(v) for v in np.percentile(values, [25, 50, 75])] if len(values) else [math.nan] * 3

    return {
        "courses": n,
        "success_rate": wins / n,
        "success_ci95": [low, high],
        "waypoints_reached_mean": float(result.reached.mean()),
        "time_s_quartiles": quartiles(result.time[ok]),
        "path_over_course_quartiles": quartiles(ratio),
        "turning_share_mean": float(result.turning_share.mean()),
    }


def write_course_figure(path: Path, result: NavigationResult, reach: float, title: str, n: int = 4) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = min(n, len(result.success))
    fig, axes = plt.subplots(1, n, figsize=(4 * n, 4), constrained_layout=True, squeeze=False)
    axes = axes[0]
    for k, ax in enumerate(axes):
        trail, points = result.trails[k, : result.steps[k] + 1], result.waypoints[k]
        ax.plot(trail[:, 0], trail[:, 1], lw=1.0, color="tab:blue", label="reference frame")
        for j, (x, y) in enumerate(points):
            ax.add_patch(plt.Circle((x, y), reach, fill=False, ls="--", color="tab:gray"))
            ax.annotate(str(j + 1), (x, y), ha="center", va="center", fontsize=9)
        ax.plot(0, 0, "k^", label="start")
        ax.set_aspect("equal")
        verdict = "reached all" if result.success[k] else f"reached {result.reached[k]}"
        ax.set_title(f"course {k}: {verdict}, {result.time[k]:.0f} s", fontsize=10)
        ax.set_xlabel("x (length units)")
    axes[0].set_ylabel("y (length units)")
    axes[0].legend(loc="best", fontsize=8)
    fig.suptitle(title)
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format=path.suffix[1:]))
    plt.close(fig)


def _write_courses_csv(path: Path, result: NavigationResult) -> None:
    """One row per course: success, waypoints reached, time, path and course length, turning share."""
    header = [
        "course",
        "success",
        "waypoints_reached",
        "time_s",
        "path_length",
        "course_length",
        "turning_share",
    ]
    rows = [
        [
            k,
            int(result.success[k]),
            int(result.reached[k]),
            f"{result.time[k]:g}",
            f"{result.path_length[k]:.4f}",
            f"{result.course_length[k]:.4f}",
            f"{result.turning_share[k]:.4f}",
        ]
        for k in range(len(result.success))
    ]
    write_csv(path, header, rows)


def _write_summary(
    path: Path, stats: dict, robot: str, body_length: float, seed: int, seeds: dict, backend: str
) -> None:
    """navigate.md: the study's one-row table."""
    q_time, q_ratio = stats["time_s_quartiles"], stats["path_over_course_quartiles"]
    low, high = stats["success_ci95"]
    where = " in MuJoCo" if backend == "mujoco" else ""
    on = (
        " The robot is MuJoCo's (snake_dqn.physics; pose measured, joints as commanded); the "
        "primitives and the rule's gait knowledge are the kinematic ones."
        if backend == "mujoco"
        else ""
    )
    text = "\n".join(
        [
            f"# Navigation from learned primitives: {robot}{where}",
            "",
            f"{stats['courses']} random courses of 5 waypoints (legs of 2-4 body lengths, body length "
            f"{body_length:g}; course seed {seed}), every course from the evaluation start; "
            f"primitive seeds {seeds}. Rule: snake_dqn/apps/navigate.py.{on}",
            "",
            "| courses | success rate [95% CI] | waypoints reached (mean) "
            "| time of a successful course, s (median [IQR]) "
            "| path / straight-line course (median [IQR]) | share of actions turning |",
            "|---:|---|---:|---|---|---:|",
            f"| {stats['courses']} | {stats['success_rate']:.2f} [{low:.2f}, {high:.2f}] "
            f"| {stats['waypoints_reached_mean']:.2f} "
            f"| {q_time[1]:.0f} [{q_time[0]:.0f}, {q_time[2]:.0f}] "
            f"| {q_ratio[1]:.2f} [{q_ratio[0]:.2f}, {q_ratio[2]:.2f}] "
            f"| {stats['turning_share_mean']:.2f} |",
            "",
        ]
    )
    atomic_write(path, lambda tmp: tmp.write_text(text))


def navigation_study(
    primitives: Primitives,
    out: Path,
    courses: int = 50,
    seed: int = 0,
    max_steps: int | None = None,
    backend: str = "kinematic",
) -> dict:
    """`courses` random courses of 5 waypoints: navigate.md, courses.csv, navigate_courses.png; on
    the kinematic robot or (backend "mujoco") its MuJoCo stand-in with the default parameters."""
    out = Path(out)
    waypoints = random_courses(courses, primitives.body_length, seed=seed)
    physics = {} if backend == "mujoco" else None
    result = navigate(primitives, waypoints, max_steps=max_steps, physics=physics)
    stats = summary(result)
    robot = primitives.forward.env_kwargs["robot"]
    seeds = {name: getattr(primitives, name).seed for name in PRIMITIVES}

    _write_courses_csv(out / "courses.csv", result)
    _write_summary(out / "navigate.md", stats, robot, primitives.body_length, seed, seeds, backend)
    write_json(out / "navigate.json", {"robot": robot, "backend": backend, "seeds": seeds, **stats})
    reach = primitives.body_length
    write_course_figure(
        out / "navigate_courses.png", result, reach, f"{robot}: four of the {courses} courses"
    )
    write_course_animation(out / "navigate_course.gif", primitives, result, 0, f"{robot}: course 0")
    return stats


def write_course_animation(path: Path, primitives: Primitives, result: NavigationResult, k: int, title: str):
    """An animation of course k like the evaluation's (the links, the trail), its waypoints marked;
    at most 240 frames (every n-th action for a longer course)."""
    from ..analysis.animation import write_rollout_animation

    n = int(result.steps[k]) + 1
    every = max(1, math.ceil(n / 240))
    frames = np.arange(0, n, every)
    poses, alphas = result.poses[k, frames], result.alphas[k, frames]
    rollout = {
        "x": poses[None, :, 0],
        "y": poses[None, :, 1],
        "theta": poses[None, :, 2],
        "alpha": alphas[None],
        "t": frames * primitives.env.t_interval,
    }
    return write_rollout_animation(path, primitives.robot, rollout, 0, title, marks=result.waypoints[k])


# ------------------------------------------------------------------------------------------ CLI

USAGE = """usage: python -m snake_dqn.apps.navigate run_dirs=[FORWARD,ROTATE_LEFT,ROTATE_RIGHT]
                                   [waypoints=[[x,y],...]] [out=DIR] [courses=50] [seed=0]
                                   [backend=kinematic|mujoco]

  run_dirs   three training runs: a forward, a rotate_left and a rotate_right one (same robot)
  waypoints  one course to follow (prints the result as JSON); without it, the study below
  out        where the study writes navigate.md, courses.csv, navigate.json, navigate_courses.png
  courses    random courses of 5 waypoints in the study (default 50)
  seed       the courses' random seed (default 0)
  backend    the robot the courses run on: the kinematic model (default) or its MuJoCo stand-in"""
KEYS = {"run_dirs", "waypoints", "out", "courses", "seed", "backend"}
BACKENDS = ("kinematic", "mujoco")


def _parse(argv: list[str]) -> dict:
    args = parse_key_values(argv, KEYS, USAGE)
    if "run_dirs" not in args:
        raise NavigationError("run_dirs is required (run_dirs=[FORWARD,ROTATE_LEFT,ROTATE_RIGHT])")
    if not isinstance(args["run_dirs"], list):
        raise NavigationError(f"run_dirs={args['run_dirs']!r} must be a list of 3 run directories")
    courses = args.get("courses", 50)
    if isinstance(courses, bool) or not isinstance(courses, int) or courses < 1:
        raise NavigationError(f"courses={courses!r} is invalid: must be a positive integer")
    if args.get("backend", "kinematic") not in BACKENDS:
        raise NavigationError(f"backend={args['backend']!r} is invalid: 'kinematic' or 'mujoco'")
    if "waypoints" not in args and "out" not in args:
        raise NavigationError("give waypoints=[[x,y],...] (one course) or out=DIR (the study)")
    if "waypoints" in args:
        try:
            points = np.asarray(args["waypoints"], dtype=float)
        except (TypeError, ValueError):
            raise NavigationError(
                f"waypoints={args['waypoints']!r} must be a list of [x, y] numbers"
            ) from None
        if points.ndim != 2 or points.shape[1] != 2 or not np.all(np.isfinite(points)):
            raise NavigationError(f"waypoints={args['waypoints']!r} must be a list of finite [x, y] pairs")
    return args


def _navigate_command(argv: list[str]) -> dict:
    args = _parse(argv)
    primitives = load_primitives(args["run_dirs"])
    backend = args.get("backend", "kinematic")
    if "waypoints" not in args:
        courses, seed = int(args.get("courses", 50)), int(args.get("seed", 0))
        return navigation_study(primitives, Path(args["out"]), courses, seed, backend=backend)
    physics = {} if backend == "mujoco" else None
    result = navigate(primitives, np.asarray(args["waypoints"], dtype=float), physics=physics)
    return {
        "success": bool(result.success[0]),
        "waypoints_reached": int(result.reached[0]),
        "time_s": float(result.time[0]),
        "path_length": float(result.path_length[0]),
        "course_length": float(result.course_length[0]),
    }


def main(argv: list[str] | None = None) -> None:
    run_command(argv, USAGE, _navigate_command)


if __name__ == "__main__":
    main()
