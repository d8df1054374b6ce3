# @package _global_
# The released code's settings with one difference to Table 1 taken back: one gradient step on the minibatch instead of one per sample.
defaults:
  - released_code
  - _self_

tag: released_minibatch
agent:
  update: minibatch
