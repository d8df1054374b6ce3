# @package _global_
# Table 1 with one change: P0 weight c2 = 1 instead of 10 (the yardstick stays the paper's task).
tag: c2_1
task:
  c2: 1.0
