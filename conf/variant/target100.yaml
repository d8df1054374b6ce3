# @package _global_
# Table 1 with one change: C_update 100 instead of 20.
tag: target100
agent:
  target_update: 100
