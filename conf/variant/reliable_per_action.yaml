# @package _global_
# The reliable config with the standard DQN architecture instead of the paper's state-action form:
# the state alone in, one Q value per action out, ReLU 64/64 as Stable-Baselines3's DQN
# (snake_dqn/networks/per_action.py), on the torch engine. Does the 5-input form matter?
defaults:
  - reliable
  - _self_

tag: reliable_per_action
agent:
  engine: torch
  network:
    _target_: snake_dqn.networks.per_action_mlp
