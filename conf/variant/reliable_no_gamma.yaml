# @package _global_
# The reliable config with one of its changes taken back (no_gamma).
defaults:
  - reliable
  - _self_

tag: reliable_no_gamma
agent:
  gamma: 0.99
