# @package _global_
# The released code's settings with one difference to Table 1 taken back: random episode starts instead of the fixed start shape.
defaults:
  - released_code
  - _self_

tag: released_random_start
agent:
  start: random
