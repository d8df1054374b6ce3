# @package _global_
# The reliable config with one of its changes taken back (no_c3).
defaults:
  - reliable
  - _self_

tag: reliable_no_c3
task:
  c3: 1.0
