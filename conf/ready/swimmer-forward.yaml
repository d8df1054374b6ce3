# @package _global_
# +experiment=robot_ready's job for swimmer forward: reliable's job (conf/pair/swimmer-forward.yaml) with the
# sample-efficient change on top (conf/efficiency/relabel7_u16_reversal.yaml).
defaults:
  - /pair: swimmer-forward
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
