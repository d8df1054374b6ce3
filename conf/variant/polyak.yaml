# @package _global_
# Table 1 with one change: a soft target update every iteration (tau 0.01) instead of copies every 20.
tag: polyak
agent:
  target_update: 1
  target_tau: 0.01
