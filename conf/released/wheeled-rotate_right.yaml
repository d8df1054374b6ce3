# @package _global_
# +experiment=released_code's job for the wheeled robot's rotate right task: the released code's
# settings (conf/variant/released_code.yaml) with the runner's own reward weights for this task
# (DeepRobots 6402b0b, utils/learning_helper.py, left_reward_function mirrored, the runner having no
# right turn: c_t 50, c_zero_t 20; Eq. 10 has no c3). The wheeled robot stays in Eq. 4's frame (link
# 1): the runner's wheeled frame was not compared.
defaults:
  - /variant: released_code
  - override /robot: wheeled
  - override /task: rotate_right

task:
  c1: 50.0
  c2: 20.0
