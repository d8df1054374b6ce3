"""Greedy rollout of a saved run: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS].

Loads run_dir/checkpoint.pt (with the config saved inside it), rolls every seed's greedy policy out
from the documented start state (robot.start_shape(), theta = 0) for `duration` seconds (default: the
task's eval_duration, 200 s translation and 400 s rotation), and writes, per seed, eval_<duration>s/
rollout.csv, metrics.json and gait.png; prints the displacements as JSON.
"""

from __future__ import annotations

import sys

from ..common.errors import UsageError
from .cli import parse_key_values, run_command

USAGE = """usage: python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS] [gait_figure=BOOL] [video=BOOL]
                                    [backend=kinematic|mujoco]

  run_dir      a training run's directory (it holds checkpoint.pt)
  duration     seconds of the greedy rollout (default: the task's eval_duration, 200 or 400)
  gait_figure  also draw gait.png per seed (default: true)
  video        also write rollout.gif per seed (and rollout.mp4 where ffmpeg exists; default: false)
  backend      the robot to roll the policy out on (default: the one it trained on); another one
               writes eval_<duration>s_<backend>/ (a kinematic-trained gait run in MuJoCo: transfer)"""
KEYS = {"run_dir", "duration", "gait_figure", "video", "backend"}


def _evaluate_command(argv: list[str]):
    args = parse_key_values(argv, KEYS, USAGE)
    if "run_dir" not in args:
        raise UsageError("run_dir is required (python -m snake_dqn.evaluate run_dir=PATH)")
    flags = {key: args.get(key, key == "gait_figure") for key in ("gait_figure", "video")}
    for key, value in flags.items():
        if not isinstance(value, bool):
            raise UsageError(f"{key}={value!r} is invalid: must be true or false")
    backend = args.get("backend")
    from ..run.evaluation import evaluate_run  # torch and the rollout load once the input is right

    results = evaluate_run(
        str(args["run_dir"]), args.get("duration"), flags["gait_figure"], flags["video"], backend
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
