"""Benchmark the exact reconstruction step against the ODE-solver methods (issue: foundation §5).

For each robot: one `step` (single call, and per state in a batch of 64) against (a) scipy `odeint`
over linspace(0, t_interval, 11), the released code's method, and (b) `solve_ivp` DOP853 at
rtol = atol = 1e-12, the accuracy reference. Errors are the largest |x, y, theta| difference from (b)
over the same random steps. Every figure in the printed table is measured in this run.

    python experiments/bench_step.py [--steps N]
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
from scipy.integrate import odeint, solve_ivp

from snake_dqn.robots import StepMemo, Swimmer, WheeledSnake, wrap_angle

BATCH = 64
HEADER = (
    "| method | time per step (us) | speed-up vs odeint | max error vs DOP853 | odeint error / this error |\n"
    "|---|---:|---:|---:|---:|"
)


def full_rhs(robot, alpha_dot):
    def rhs(q):
        xi = robot.body_velocity(q[3:], alpha_dot)
        c, s = np.cos(q[2]), np.sin(q[2])
        return np.concatenate([[c * xi[0] - s * xi[1], s * xi[0] + c * xi[1], xi[2]], alpha_dot])

    return rhs


def odeint_step(robot, pose, alpha, alpha_dot, duration):
    rhs = full_rhs(robot, alpha_dot)
    return odeint(lambda q, t: rhs(q), np.concatenate([pose, alpha]), np.linspace(0, duration, 11))[-1, :3]


def reference_step(robot, pose, alpha, alpha_dot, duration):
    rhs = full_rhs(robot, alpha_dot)
    sol = solve_ivp(
        lambda t, q: rhs(q), (0, duration), np.concatenate([pose, alpha]), "DOP853", rtol=1e-12, atol=1e-12
    )
    return sol.y[:3, -1]


def sample_steps(robot, duration, n, rng):
    """Random starts and paper-grid actions whose path stays inside the limits and off the margin."""
    actions = np.array([[a, b] for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)]) * np.pi / 8
    found = []
    while len(found) < n:
        alpha = rng.uniform(robot.joint_limits[:, 0], robot.joint_limits[:, 1])
        alpha_dot = actions[rng.integers(len(actions))]
        end = alpha + alpha_dot * duration
        inside = np.all((end > robot.joint_limits[:, 0]) & (end < robot.joint_limits[:, 1]))
        if inside and robot.path_singularity_distance(alpha, end) > robot.singularity_margin:
            found.append((rng.uniform(-1, 1, 3), alpha, alpha_dot))
    return found


def best_time(fn, repeats: int) -> float:
    """The fastest of `repeats` calls, in seconds (after one warm-up call): noise only adds time."""
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.min(times))


def error(a, b):
    d = np.abs(a - b)
    d[2] = abs(wrap_angle(a[2] - b[2]))
    return d.max()


def bench(name, robot, duration, n_steps, rng):
    steps = sample_steps(robot, duration, n_steps, rng)
    exact_err = odeint_err = 0.0
    t_step = t_odeint = t_ref = 0.0
    for step in steps:
        args = (robot, *step, duration)
        ref = reference_step(*args)
        exact_err = max(exact_err, error(robot.step(*args[1:]).pose, ref))
        odeint_err = max(odeint_err, error(odeint_step(*args), ref))
        t_step += best_time(lambda args=args: robot.step(*args[1:]), 20)
        t_odeint += best_time(lambda args=args: odeint_step(*args), 3)
        t_ref += best_time(lambda args=args: reference_step(*args), 1)
    t_step, t_odeint, t_ref = (t / len(steps) for t in (t_step, t_odeint, t_ref))
    batch = [steps[i % len(steps)] for i in range(BATCH)]
    poses, alphas, alpha_dots = (np.array(column) for column in zip(*batch))
    t_batch = best_time(lambda: robot.step(poses, alphas, alpha_dots, duration), 20) / BATCH
    # As training uses it: every (joint state, action) seen before, so each step is a memo lookup and
    # one SE(2) composition (the values are the exact step's, bit for bit).
    memo = StepMemo(robot)
    memo.step(poses, alphas, alpha_dots, duration)
    t_memo = best_time(lambda: memo.step(poses, alphas, alpha_dots, duration), 20) / BATCH
    memo_err = max(
        error(memo.step(poses[i : i + 1], alphas[i : i + 1], alpha_dots[i : i + 1], duration).pose[0], ref_i)
        for i, ref_i in ((i, reference_step(robot, *batch[i], duration)) for i in range(0, BATCH, 8))
    )
    us = 1e6
    rows = [
        (
            f"{name} `step`, single",
            t_step * us,
            t_odeint / t_step,
            exact_err,
            odeint_err / max(exact_err, 1e-16),
        ),
        (f"{name} `step`, batch of {BATCH} (per state)", t_batch * us, t_odeint / t_batch, exact_err, None),
        (
            f"{name} `StepMemo.step`, batch of {BATCH}, states seen before (training)",
            t_memo * us,
            t_odeint / t_memo,
            memo_err,
            None,
        ),
        (f"{name} odeint, 11 points (released code)", t_odeint * us, 1.0, odeint_err, 1.0),
        (f"{name} solve_ivp DOP853 1e-12 (reference)", t_ref * us, t_odeint / t_ref, 0.0, None),
    ]
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=30, help="random steps per robot")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(
        f"Machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}, numpy {np.__version__}; {args.steps} random steps per robot\n"
    )
    print(HEADER)
    for name, robot, duration in [("wheeled", WheeledSnake(), 2.0), ("swimmer", Swimmer(), 4.0)]:
        for label, micros, speedup, err, accuracy in bench(name, robot, duration, args.steps, rng):
            acc = "" if accuracy is None else f"{accuracy:.3g}x"
            print(f"| {label} | {micros:.1f} | {speedup:.1f}x | {err:.2e} | {acc} |")


if __name__ == "__main__":
    main()
