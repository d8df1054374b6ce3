# @package _global_
# Table 1 with one change: every episode from the start shape, theta 0, instead of a random s_1.
tag: fixed_start
agent:
  start: fixed
