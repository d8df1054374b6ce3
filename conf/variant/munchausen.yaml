# @package _global_
# Munchausen-DQN (Vieillard et al., NeurIPS 2020) on the reliable config: the scaled log-policy bonus
# and the soft target (snake_dqn/algorithms/munchausen.py) with the paper's tau 0.03, alpha 0.9,
# l0 -1 and its Huber loss, torch engine.
defaults:
  - reliable
  - _self_

tag: munchausen
agent:
  engine: torch
  loss: huber
  learner:
    _target_: snake_dqn.algorithms.munchausen.MunchausenLearner
    tau: 0.03
    alpha: 0.9
    clip: -1.0
