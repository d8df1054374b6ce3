# @package _global_
# PROBED, NOT ADOPTED (docs/robot_ready.md: on wheeled forward, seeds 0-31, it loses the start
# shape and every start against robot_ready; robot_ready's defaults are unchanged). A delay drawn per
# episode: every episode of every seed trains at a latency drawn from {0, 1, 2} (task.latency_choices),
# delay-aware, the observation carrying 2 pending slots and the episode's latency, so one policy serves
# all three; the evaluations during training at task.latency 0 (from every start too), the final one
# also at 1 and 2 (eval.fraction_by_latency). After a +ready job it drops what a delay refuses: the
# time reversal of relabel7_u16_reversal (relabel7_u16 stays: the heading relabels hold under latency)
# and the null-action mask.
#   python -m snake_dqn.train +ready=wheeled-rotate_right +latency=aware_k012 seed=0 n_seeds=32
#   python -m snake_dqn.evaluate run_dir=RUN task.latency=2
task:
  latency: 0
  latency_choices: [0, 1, 2]
  latency_aware: true
agent:
  symmetry: []
  mask_null_actions: false

tag: aware_k012
