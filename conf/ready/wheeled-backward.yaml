# @package _global_
# +experiment=robot_ready's job for wheeled backward: reliable's job (conf/pair/wheeled-backward.yaml) with the
# sample-efficient change on top (conf/efficiency/relabel7_u16_reversal.yaml).
defaults:
  - /pair: wheeled-backward
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
