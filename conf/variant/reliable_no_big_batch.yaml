# @package _global_
# The reliable config with one of its changes taken back (no_big_batch).
defaults:
  - reliable
  - _self_

tag: reliable_no_big_batch
agent:
  minibatch_size: 8
