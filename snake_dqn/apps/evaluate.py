"""Greedy rollout of a saved run: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS].

Loads run_dir/checkpoint.pt (with the config saved inside it), rolls every seed's greedy policy out
from the documented start state (robot.start_shape(), theta = 0) for `duration` seconds (default: the
task's eval_duration, 200 s translation and 400 s rotation), and writes, per seed, eval_<duration>s/
rollout.csv, metrics.json and gait.png; prints the displacements as JSON. In another condition than the
run's own: `backend=mujoco`, `task.latency=K`, `robot=randomized`, and `every_start=true
[off_lattice_starts=8]` from every lattice start (and random ones off it), e.g.

    python -m snake_dqn.evaluate run_dir=RUN task.latency=2
"""

from __future__ import annotations

import sys

from ..common.errors import UsageError
from ..run.evaluate_args import checked_duration, checked_run_dir, checked_starts
from .cli import parse_key_values, run_command

USAGE = """usage: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS] [gait_figure=BOOL] [video=BOOL]
                                    [backend=kinematic|mujoco] [task.latency=K] [robot=exact|randomized]
                                    [every_start=BOOL] [off_lattice_starts=N]

  run_dir             a training run's directory (it holds checkpoint.pt)
  duration            seconds of the greedy rollout (default: the task's eval_duration, 200 or 400)
  gait_figure         also draw gait.png per seed (default: true)
  video               also write rollout.gif per seed (and rollout.mp4 where ffmpeg exists; default: false)
  backend             the robot to roll the policy out on (default: the one it trained on); another one
                      writes eval_<duration>s_<backend>/ (a kinematic-trained gait run in MuJoCo: transfer)
  task.latency        actions of latency (default: the run's own); another one writes
                      eval_<duration>s_latency<K>/. A run trained with task.latency_choices takes any K up
                      to their largest; one without pending actions in its observation runs delay-unaware
  robot               exact (default) or randomized: the run's robot.randomize ranges (those of
                      +variant=randomized for a run trained without), writes eval_<duration>s_randomized/
  every_start         also from every joint state of the lattice, each against the optimum from it
                      (default: false; the kinematic robot)
  off_lattice_starts  with every_start, also from N random starts off the lattice (robot_ready's: 8)

Every fraction is of the optimal policy of the paper's task, on the exact robot, without latency, from
the same start; with a latency, metrics.json also gives the delay MDP's optimum as such a fraction
(delay_optimum_fraction)."""
KEYS = {
    "run_dir",
    "duration",
    "gait_figure",
    "video",
    "backend",
    "task",
    "robot",
    "every_start",
    "off_lattice_starts",
}


def _task_latency(args: dict):
    """task.latency=K (the one task key the command takes), or None."""
    task = args.get("task")
    if task is None:
        return None
    if not isinstance(task, dict) or set(task) != {"latency"}:
        others = [key for key in task if key != "latency"] if isinstance(task, dict) else []
        name, value = (f"task.{others[0]}", task[others[0]]) if others else ("task", task)
        raise UsageError(f"{name}={value!r} is not a key (of task, the command takes task.latency)")
    return task["latency"]


def _evaluate_command(argv: list[str]):
    args = parse_key_values(argv, KEYS, USAGE)
    if "run_dir" not in args:
        raise UsageError("run_dir is required (python -m snake_dqn.evaluate run_dir=PATH)")
    flags = {key: args.get(key, key == "gait_figure") for key in ("gait_figure", "video")}
    for key, value in flags.items():
        if not isinstance(value, bool):
            raise UsageError(f"{key}={value!r} is invalid: must be true or false")
    backend, latency = args.get("backend"), _task_latency(args)
    checked_run_dir(args["run_dir"])
    checked_duration(args.get("duration"))
    checked_starts(args.get("every_start", False), args.get("off_lattice_starts", 0))
    from ..run.evaluation import evaluate_run  # torch and the rollout load once the input is right

    results = evaluate_run(
        str(args["run_dir"]),
        args.get("duration"),
        flags["gait_figure"],
        flags["video"],
        backend,
        latency=latency,
        robot=args.get("robot"),
        every_start=args.get("every_start", False),
        off_lattice_starts=args.get("off_lattice_starts", 0),
    )
    for result in results:  # the JSON goes to stdout; where the files went, to the console
        written = result.pop("written")  # this call's files, not those of an earlier call
        print(
            f"seed {result['seed']}: outputs in {result['outputs']} ({', '.join(written)})", file=sys.stderr
        )
    return results if len(results) > 1 else results[0]


def main(argv: list[str] | None = None) -> None:
    run_command(argv, USAGE, _evaluate_command)


if __name__ == "__main__":
    main()
