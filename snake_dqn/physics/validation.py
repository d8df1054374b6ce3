"""How far the MuJoCo swimmer departs from the kinematic one, per gait cycle.

    python -m snake_dqn.physics.validation [out=results/physics]

The gait: the square loop of the four single-joint actions from the start shape (each joint swings
through its whole range in one action at t_interval 4 s), run for `cycles` cycles in both models from
the same pose. The departure: the distance between the two net displacements, per cycle, as a
fraction of the kinematic displacement per cycle, and the difference in net rotation. Rows vary one
physical parameter at a time from the light, stiff baseline: link mass (inertia), servo gains (lag),
MuJoCo's time step.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..robots import Swimmer
from .model import PhysicsParams
from .sim import MujocoSwimmers

#: the square loop of single-joint actions (joint velocities in units of a_max)
SQUARE = ((-1, 0), (0, -1), (1, 0), (0, 1))


def kinematic_cycle(robot: Swimmer, velocities: np.ndarray, t_interval: float, cycles: int) -> np.ndarray:
    """Net (x, y, theta) of `cycles` cycles from the start shape at the origin, exact."""
    pose, alpha = np.zeros(3), robot.start_shape()
    turned = 0.0
    for _ in range(cycles):
        for v in velocities:
            result = robot.step(pose, alpha, v, t_interval)
            pose, alpha, turned = result.pose, result.alpha, turned + float(result.dtheta)
    return np.array([pose[0], pose[1], turned])


def simulated_cycle(
    robot: Swimmer, velocities: np.ndarray, t_interval: float, cycles: int, params: PhysicsParams
) -> np.ndarray:
    sim = MujocoSwimmers(robot, 1, params)
    sim.reset(robot.start_shape()[None])
    turned = 0.0
    for _ in range(cycles):
        for v in velocities:
            turned += float(sim.act(v[None], t_interval)[0])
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


#: rows of the table: (label, changes to the baseline)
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


def validation_table(cycles: int = 2, link_length: float = 4.0, t_interval: float = 4.0) -> list[dict]:
    robot = Swimmer(link_length=link_length)
    velocities = np.array(SQUARE, dtype=float) * (np.pi / 8)
    return [
        {"row": label, **departure(robot, velocities, t_interval, cycles, replace(BASELINE, **changes))}
        for label, changes in ROWS
    ]


USAGE = """python -m snake_dqn.physics.validation [out=results/physics] [cycles=2]
The MuJoCo swimmer's departure from the kinematic one per gait cycle, one physical parameter at a
time: writes validation.md, .csv and .json under out."""

HEADER = [
    "physics",
    "translation error (of the cycle's displacement)",
    "rotation error (rad/cycle)",
    "ms/action",
]


def _run(argv: list[str]) -> dict:
    from ..evaluate import EvaluationError, parse_key_values
    from ..io import write_csv, write_json
    from ..report.tables import markdown_table, write_markdown

    args = parse_key_values(argv, {"out", "cycles"}, USAGE)
    cycles = args.get("cycles", 2)
    if isinstance(cycles, bool) or not isinstance(cycles, int) or cycles < 1:
        raise EvaluationError(f"cycles={cycles!r} is invalid: must be a positive integer")
    out = Path(args.get("out", "results/physics"))
    rows = validation_table(cycles)
    table = [
        [r["row"], r["translation_error"], r["rotation_error_rad_per_cycle"], r["ms_per_action"]]
        for r in rows
    ]
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "validation.csv", HEADER, table)
    write_json(out / "validation.json", rows)
    text = ["# MuJoCo swimmer against the kinematic model", "", __doc__.split("\n\n", 2)[2].strip(), ""]
    text += [f"`python -m snake_dqn.physics.validation cycles={cycles}`", "", markdown_table(HEADER, table)]
    write_markdown(out / "validation.md", text)
    return {"out": str(out), "rows": len(rows)}


def main(argv: list[str] | None = None) -> None:
    from ..evaluate import run_command

    run_command(argv, USAGE, _run)


if __name__ == "__main__":
    main()
