# @package _global_
# +experiment=robot_ready's job for wheeled forward: reliable's job (conf/pair/wheeled-forward.yaml) with the
# sample-efficient change on top (conf/efficiency/relabel7_u16_reversal.yaml).
defaults:
  - /pair: wheeled-forward
  - /efficiency: relabel7_u16_reversal
  - _self_

tag: robot_ready
