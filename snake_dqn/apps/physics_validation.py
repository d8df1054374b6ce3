"""How far the MuJoCo robots depart from the kinematic ones, per gait cycle.

    python -m snake_dqn.apps.physics_validation [out=results/physics]

The gait: a square loop of the four single-joint actions from the start shape, run for `cycles`
cycles in both models from the same pose. Swimmer: each joint swings through its whole range in one
action (t_interval 4 s). Wheeled snake: each joint swings by pi/4 (t_interval 2 s), the loop through
(-pi/2, pi/4) and (-pi/2, pi/2), clear of the singular corner. The departure: the distance between
the two net displacements, per cycle, as a fraction of the kinematic displacement per cycle, and the
difference in net rotation. Rows vary one physical parameter at a time from a baseline: link mass
(inertia), servo gains (lag), torque limit, MuJoCo's time step and, for the wheeled snake, the wheels'
friction (slip).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..physics.model import PhysicsParams, WheeledPhysicsParams
from ..physics.sim import simulator_for
from ..robots import Swimmer, WheeledSnake
from ..robots.base import KinematicRobot

#: the square loop of single-joint actions (joint velocities in units of a_max)
SQUARE = ((-1, 0), (0, -1), (1, 0), (0, 1))
#: the wheeled snake's: joint 1 towards its lower limit, then joint 2 towards its upper one
WHEELED_SQUARE = ((-1, 0), (0, 1), (1, 0), (0, -1))


def kinematic_cycle(
    robot: KinematicRobot, velocities: np.ndarray, t_interval: float, cycles: int
) -> np.ndarray:
    """Net (x, y, theta) of `cycles` cycles from the start shape at the origin, exact."""
    pose, alpha = np.zeros(3), robot.start_shape()
    turned = 0.0
    for _ in range(cycles):
        for v in velocities:
            result = robot.step(pose, alpha, v, t_interval)
            pose, alpha, turned = result.pose, result.alpha, turned + float(result.dtheta)
    return np.array([pose[0], pose[1], turned])


def simulated_cycle(
    robot: KinematicRobot, velocities: np.ndarray, t_interval: float, cycles: int, params: PhysicsParams
) -> np.ndarray:
    sim = simulator_for(robot)(robot, 1, params)
    sim.reset(robot.start_shape()[None])
    turned = 0.0
    for _ in range(cycles):
        for v in velocities:
            turned += float(sim.act(v[None], t_interval)[0][0])
    pose = sim.pose()[0]
    return np.array([pose[0], pose[1], turned])


def departure(robot, velocities, t_interval, cycles, params) -> dict:
    exact = kinematic_cycle(robot, velocities, t_interval, cycles)
    start = time.perf_counter()
    simulated = simulated_cycle(robot, velocities, t_interval, cycles, params)
    seconds = time.perf_counter() - start
    return {
        "translation_error": float(np.hypot(*(simulated[:2] - exact[:2])) / np.hypot(*exact[:2])),
        "rotation_error_rad_per_cycle": float(abs(simulated[2] - exact[2]) / cycles),
        "exact_per_cycle": (exact / cycles).tolist(),
        "simulated_per_cycle": (simulated / cycles).tolist(),
        "ms_per_action": 1000.0 * seconds / (cycles * len(velocities)),
    }


#: rows of the swimmer's table: (label, changes to the baseline)
ROWS = [
    ("baseline: mass 0.01, kp 2000, kv 200, dt 0.001", {}),
    ("mass 0.1", {"link_mass": 0.1}),
    ("mass 1", {"link_mass": 1.0}),
    ("mass 10", {"link_mass": 10.0, "timestep": 0.002}),
    ("servo kp 200, kv 20", {"servo_kp": 200.0, "servo_kv": 20.0}),
    ("servo kp 50, kv 5", {"servo_kp": 50.0, "servo_kv": 5.0}),
    ("torque limit 2", {"torque_limit": 2.0}),
    ("dt 0.01 (mass 0.1, the env's default)", {"link_mass": 0.1, "timestep": 0.01}),
]
BASELINE = PhysicsParams(link_mass=0.01, timestep=0.001)
#: the wheeled snake's rows
WHEELED_ROWS = [
    ("baseline: mass 1, friction 5, kp 2000, kv 200, dt 0.002", {}),
    ("friction 1", {"friction": 1.0}),
    ("friction 0.3", {"friction": 0.3}),
    ("friction 0.1 (slip)", {"friction": 0.1}),
    ("friction 0.03 (slip)", {"friction": 0.03}),
    ("mass 0.1", {"link_mass": 0.1}),
    ("mass 10", {"link_mass": 10.0}),
    ("servo kp 50, kv 5", {"servo_kp": 50.0, "servo_kv": 5.0}),
    ("torque limit 2", {"torque_limit": 2.0}),
    ("dt 0.01 (the env's default)", {"timestep": 0.01}),
]
WHEELED_BASELINE = WheeledPhysicsParams(timestep=0.002)


def validation_table(cycles: int = 2, link_length: float = 4.0, t_interval: float = 4.0) -> list[dict]:
    """The swimmer's rows."""
    robot = Swimmer(link_length=link_length)
    velocities = np.array(SQUARE, dtype=float) * (np.pi / 8)
    return [
        {"row": label, **departure(robot, velocities, t_interval, cycles, replace(BASELINE, **changes))}
        for label, changes in ROWS
    ]


def one_step_departure(
    params: WheeledPhysicsParams,
    t_interval: float = 2.0,
    copies: int = 8,
    actions: int = 25,
    near: float = 0.5,
) -> dict:
    """The wheeled env's steps against the kinematic step from the same state: random actions from
    random starts (seeds 0..copies-1), each kinematic step taken from the simulated robot's pose and
    commanded joint state. Mean |dx error| / mean |dx| of the accepted steps whose commanded joint
    path stays `near` radians or more from the singular lines, and of those that come closer."""
    from ..envs import SnakeVectorEnv
    from ..physics.env import MujocoVectorEnv

    kwargs = {"robot": "wheeled", "task": "forward", "t_interval": t_interval}
    sim = MujocoVectorEnv(copies, max_episode_steps=None, physics=params, **kwargs)
    exact = SnakeVectorEnv(copies, max_episode_steps=None, **kwargs)
    sim.reset(seed=list(range(copies)))
    exact.reset(seed=list(range(copies)))
    rng, robot = np.random.default_rng(0), exact.robot
    rows = []
    for _ in range(actions):
        a = rng.integers(0, len(exact.action_values), copies)
        exact.pose, exact.alpha = sim.pose.copy(), sim.sim.command.copy()
        path = robot.joint_path(exact.alpha, exact.action_values[a], t_interval)
        distance = robot.path_clearance(path)
        simulated, kinematic = sim.step(a)[4], exact.step(a)[4]
        moved = ~kinematic["rejected"]
        error = np.abs(simulated["dx"] - kinematic["dx"])
        rows += zip(distance[moved], error[moved], np.abs(kinematic["dx"])[moved])
    distance, error, size = np.array(rows).T

    def ratio(mask):
        return float(error[mask].mean() / size[mask].mean()) if mask.any() else float("nan")

    return {"one_step_far": ratio(distance >= near), "one_step_near": ratio(distance < near)}


def wheeled_validation_table(
    cycles: int = 2, link_length: float = 2.0, t_interval: float = 2.0
) -> list[dict]:
    """The wheeled snake's rows: the gait cycle's departure and the one-step departure."""
    robot = WheeledSnake(link_length=link_length)
    velocities = np.array(WHEELED_SQUARE, dtype=float) * (np.pi / 8)
    rows = []
    for label, changes in WHEELED_ROWS:
        params = replace(WHEELED_BASELINE, **changes)
        cycle = departure(robot, velocities, t_interval, cycles, params)
        rows.append({"row": label, **cycle, **one_step_departure(params, t_interval)})
    return rows


USAGE = """python -m snake_dqn.apps.physics_validation [out=results/physics] [cycles=2]
The MuJoCo robots' departure from the kinematic ones per gait cycle, one physical parameter at a
time: writes validation.md, .csv and .json under out."""

HEADER = [
    "robot",
    "physics",
    "translation error (of the cycle's displacement)",
    "rotation error (rad/cycle)",
    "ms/action",
    "one-step dx error, far from singular lines",
    "near them (< 0.5 rad)",
]


def _run(argv: list[str]) -> dict:
    from ..common.errors import UsageError
    from ..common.files import write_csv, write_json
    from ..common.tables import markdown_table, write_markdown
    from .cli import parse_key_values

    args = parse_key_values(argv, {"out", "cycles"}, USAGE)
    cycles = args.get("cycles", 2)
    if isinstance(cycles, bool) or not isinstance(cycles, int) or cycles < 1:
        raise UsageError(f"cycles={cycles!r} is invalid: must be a positive integer")
    out = Path(args.get("out", "results/physics"))
    rows = [{"robot": "swimmer", **r} for r in validation_table(cycles)]
    rows += [{"robot": "wheeled", **r} for r in wheeled_validation_table(cycles)]
    table = [
        [r["robot"], r["row"], r["translation_error"], r["rotation_error_rad_per_cycle"], r["ms_per_action"]]
        + [r.get("one_step_far", "-"), r.get("one_step_near", "-")]
        for r in rows
    ]
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "validation.csv", HEADER, table)
    write_json(out / "validation.json", rows)
    text = ["# The MuJoCo robots against the kinematic models", "", __doc__.split("\n\n", 2)[2].strip(), ""]
    command = f"`python -m snake_dqn.apps.physics_validation cycles={cycles}`"
    text += [command, "", markdown_table(HEADER, table)]
    write_markdown(out / "validation.md", text)
    return {"out": str(out), "rows": len(rows)}


def main(argv: list[str] | None = None) -> None:
    from .cli import run_command

    run_command(argv, USAGE, _run)


if __name__ == "__main__":
    main()
