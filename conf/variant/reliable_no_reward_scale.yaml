# @package _global_
# The reliable config with one of its changes taken back (no_reward_scale).
defaults:
  - reliable
  - _self_

tag: reliable_no_reward_scale
agent:
  reward_scale: 1.0
