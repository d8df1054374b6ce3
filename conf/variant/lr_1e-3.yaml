# @package _global_
# Table 1 with one change: RMSprop learning rate 1e-3 instead of 2e-4.
tag: lr_1e-3
agent:
  lr: 0.001
