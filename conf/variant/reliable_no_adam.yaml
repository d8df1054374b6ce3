# @package _global_
# The reliable config with one of its changes taken back (no_adam).
defaults:
  - reliable
  - _self_

tag: reliable_no_adam
agent:
  optimizer: rmsprop
