# @package _global_
# +experiment=robot_ready's job for swimmer rotate_right: reliable's job (conf/pair/swimmer-rotate_right.yaml) with, chosen on
# seeds 0-31 (docs/results/robot_ready_choice/):
#   the sample-efficient change (conf/efficiency/relabel7_u16_reversal.yaml: 7 heading relabels, time
#     reversal, 16 gradient steps per iteration, a memory of the run);
#   agent.mask_null_actions: a policy can no longer stand still pinned at a joint limit, the worst
#     starts of the translations (seeds at 0.9 from every start, wheeled forward 0.53 -> 0.84,
#     backward 0.75 -> 0.94, swimmer backward 0.78 -> 0.91).
#   agent.gamma 0.99 (Table 1's): at reliable's 0.9 the task's own optimum reaches only 0.875 of the
#     paper's from the start (pi/2, pi/2) (docs/results/reliable/every_start_ceiling.md), at 0.99 1.000.
defaults:
  - /pair: swimmer-rotate_right
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
agent:
  mask_null_actions: true
  gamma: 0.99
