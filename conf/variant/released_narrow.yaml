# @package _global_
# The released code's settings with one difference to Table 1 taken back: the 50/10 network of §4.3 instead of one 15,050-unit layer.
defaults:
  - released_code
  - _self_

tag: released_narrow
agent:
  hidden: [50, 10]
