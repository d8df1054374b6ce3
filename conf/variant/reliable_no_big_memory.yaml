# @package _global_
# The reliable config with one of its changes taken back (no_big_memory).
defaults:
  - reliable
  - _self_

tag: reliable_no_big_memory
agent:
  memory_size: 250
