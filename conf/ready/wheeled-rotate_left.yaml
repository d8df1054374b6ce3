# @package _global_
# +experiment=robot_ready's job for wheeled rotate_left: reliable's job (conf/pair/wheeled-rotate_left.yaml) with, chosen on
# seeds 0-31 (docs/results/robot_ready_choice/):
#   the sample-efficient change (conf/efficiency/relabel7_u16_reversal.yaml: 7 heading relabels, time
#     reversal, 16 gradient steps per iteration, a memory of the run);
#   agent.mask_null_actions: a policy can no longer stand still pinned at a joint limit, the worst
#     starts of the translations (seeds at 0.9 from every start, wheeled forward 0.53 -> 0.84,
#     backward 0.75 -> 0.94, swimmer backward 0.78 -> 0.91).
defaults:
  - /pair: wheeled-rotate_left
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
agent:
  mask_null_actions: true
