# @package _global_
# +experiment=released_code's job for the swimmer robot's forward task: the released code's settings
# (conf/variant/released_code.yaml) with the runner's own reward weights for this task (DeepRobots
# 6402b0b, utils/learning_helper.py, forward_reward_function: c_x 50, c_zero_x 50, c_theta 5). The
# runner's frame too: its swimmer (Robots/ContinuousSwimmingBot.py) reports the middle link's pose, so
# its x, theta and rewards are the middle link's (../shared/REFERENCE.md §2, §4a).
defaults:
  - /variant: released_code
  - override /robot: swimmer
  - override /task: forward

task:
  c1: 50.0
  c2: 50.0
  c3: 5.0
robot:
  params:
    reference_link: middle
