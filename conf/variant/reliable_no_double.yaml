# @package _global_
# The reliable config with one of its changes taken back (no_double).
defaults:
  - reliable
  - _self_

tag: reliable_no_double
agent:
  double: false
