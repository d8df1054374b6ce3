# @package _global_
# +experiment=released_code's job for the wheeled robot's backward task: the released code's settings
# (conf/variant/released_code.yaml) with the runner's own reward weights for this task (DeepRobots
# 6402b0b, utils/learning_helper.py, backward_reward_function: c_x 50, c_zero_x 20, c_theta 2). The
# wheeled robot stays in Eq. 4's frame (link 1): the runner's wheeled frame was not compared.
defaults:
  - /variant: released_code
  - override /robot: wheeled
  - override /task: backward

task:
  c1: 50.0
  c2: 20.0
  c3: 2.0
