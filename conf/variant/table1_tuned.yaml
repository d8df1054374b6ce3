# @package _global_
# The first landing's tuned config: lr 1e-3, C_update 100 (conf/experiment/table1_tuned.yaml).
tag: table1_tuned
agent:
  lr: 0.001
  target_update: 100
