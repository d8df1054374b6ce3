# @package _global_
# Table 1 with one change: discount 0.9 instead of 0.99 (the yardstick stays the gamma = 0.99 optimum).
tag: gamma_0.9
agent:
  gamma: 0.9
