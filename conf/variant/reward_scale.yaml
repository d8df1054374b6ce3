# @package _global_
# Table 1 with one change: stored rewards times 0.01, so Q* is of order 1 to 5 instead of 100 to 500.
tag: reward_scale
agent:
  reward_scale: 0.01
