# @package _global_
# Table 1 with one change: epsilon linear from 1 to 0.1 over the first 2,500 iterations.
tag: eps_linear
agent:
  epsilon_schedule: linear
