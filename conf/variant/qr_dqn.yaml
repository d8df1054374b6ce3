# @package _global_
# QR-DQN (Dabney et al., AAAI 2018) on the reliable config: 25 quantiles per action from the paper's
# 50/10 ReLU MLP on the state, the quantile Huber loss (snake_dqn/algorithms/qr_dqn.py), torch engine.
defaults:
  - reliable
  - _self_

tag: qr_dqn
agent:
  engine: torch
  learner:
    _target_: snake_dqn.algorithms.qr_dqn.QRDQNLearner
    n_quantiles: 25
    kappa: 1.0
