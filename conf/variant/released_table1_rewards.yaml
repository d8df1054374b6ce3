# @package _global_
# The released code's settings with one difference to Table 1 taken back: Table 1's reward weights 10/10/1 instead of 50/50/5.
defaults:
  - released_code
  - _self_

tag: released_table1_rewards
task:
  c1: 10.0
  c2: 10.0
  c3: 1.0
