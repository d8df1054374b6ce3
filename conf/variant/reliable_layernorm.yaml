# @package _global_
# The reliable config with a network of your own: the paper's 5-input state-action MLP (50/10)
# with LayerNorm after each hidden layer (snake_dqn/networks/layernorm.py), on the torch engine.
defaults:
  - reliable
  - _self_

tag: reliable_layernorm
agent:
  engine: torch
  network:
    _target_: snake_dqn.networks.layernorm_mlp
