# @package _global_
# PROBED, NOT ADOPTED (docs/robot_ready.md: on wheeled and swimmer forward, seeds 0-31, it loses the
# start shape and every start against robot_ready, and meets no latency cell; robot_ready is the one
# configuration). A delay drawn per episode: every episode of every seed trains at a latency drawn from
# {0, 1, 2} (task.latency_choices), delay-aware, the observation carrying 2 pending slots and the
# episode's latency, so one policy serves all three; the evaluations during training at task.latency 0
# (from every start too), the final one also at 1 and 2 (eval.fraction_by_latency). After a +ready job
# it drops what a delay refuses, the time reversal of relabel7_u16_reversal (relabel7_u16 stays: the
# heading relabels hold under latency), and keeps the job's null-action mask, taken at the joint state
# where the action runs (snake_dqn.envs.delay; with it, on those two tasks, 2 and 7 more seeds of 32 at
# 0.9 from every start on and off the lattice, 2 and -2 at latency 1, 9 and 1 at latency 2).
#   python -m snake_dqn.train +ready=wheeled-rotate_right +latency=aware_k012 seed=0 n_seeds=32
#   python -m snake_dqn.evaluate run_dir=RUN task.latency=2
task:
  latency: 0
  latency_choices: [0, 1, 2]
  latency_aware: true
agent:
  symmetry: []

tag: aware_k012
