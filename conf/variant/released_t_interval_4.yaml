# @package _global_
# The released code's settings with one difference to Table 1 taken back: t_interval 4 s (§5.1 for the swimmer) instead of 8.
defaults:
  - released_code
  - _self_

tag: released_t_interval_4
robot:
  t_interval: 4.0
