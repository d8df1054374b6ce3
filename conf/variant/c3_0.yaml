# @package _global_
# Table 1 with one change: R_theta weight c3 = 0 instead of 1 (the yardstick stays the paper's task).
tag: c3_0
task:
  c3: 0.0
