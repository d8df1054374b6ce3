# @package _global_
# +experiment=robot_ready's job for swimmer rotate_right: reliable's job (conf/pair/swimmer-rotate_right.yaml) with the
# sample-efficient change on top (conf/efficiency/relabel7_u16_reversal.yaml) and Table 1's discount:
# at reliable's gamma 0.9 the task's own optimum reaches only 0.875 of the paper's from the start
# (pi/2, pi/2) (docs/results/reliable/every_start_ceiling.md), at 0.99 1.000.
defaults:
  - /pair: swimmer-rotate_right
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
agent:
  gamma: 0.99
