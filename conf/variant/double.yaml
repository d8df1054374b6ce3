# @package _global_
# Table 1 with one change: the Double DQN target.
tag: double
agent:
  double: true
