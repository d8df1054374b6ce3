# @package _global_
# The reliable config with one of its changes taken back (no_replay_ratio).
defaults:
  - reliable
  - _self_

tag: reliable_no_replay_ratio
agent:
  updates_per_iteration: 1
