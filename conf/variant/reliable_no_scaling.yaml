# @package _global_
# The reliable config with one of its changes taken back (no_scaling).
defaults:
  - reliable
  - _self_

tag: reliable_no_scaling
agent:
  scale_inputs: false
