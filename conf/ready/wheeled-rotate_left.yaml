# @package _global_
# +experiment=robot_ready's job for wheeled rotate_left: reliable's job (conf/pair/wheeled-rotate_left.yaml) with the
# sample-efficient change on top (conf/efficiency/relabel7_u16_reversal.yaml).
defaults:
  - /pair: wheeled-rotate_left
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
