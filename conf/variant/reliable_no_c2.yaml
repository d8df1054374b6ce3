# @package _global_
# The reliable config with one of its changes taken back (no_c2).
defaults:
  - reliable
  - _self_

tag: reliable_no_c2
task:
  c2: 10.0
