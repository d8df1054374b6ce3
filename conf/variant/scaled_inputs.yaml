# @package _global_
# Table 1 with one change: every network input scaled to [-1, 1].
tag: scaled_inputs
agent:
  scale_inputs: true
