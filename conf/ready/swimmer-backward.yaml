# @package _global_
# +experiment=robot_ready's job for swimmer backward: reliable's job (conf/pair/swimmer-backward.yaml) with the
# sample-efficient change on top (conf/efficiency/relabel7_u16_reversal.yaml).
defaults:
  - /pair: swimmer-backward
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
