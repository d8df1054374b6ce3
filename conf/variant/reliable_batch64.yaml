# @package _global_
# The reliable config with minibatches of 64 (32 in reliable). Chosen for swimmer forward only, on
# seeds 0-95 (0-31 could not tell the candidates apart, so 32-95, also never held out, were added):
# 91/96 seeds >= 0.9 of the optimal policy against 87/96 with 32; tried beside it on seeds 0-63 and
# not better: 8 updates per iteration 56/64, lr 5e-4 53/64, null-action masking 58/64, C_update 50
# 55/64 (reliable 58/64), and the learning rate decayed to 0 (seeds 0-31: 24/32 against 30/32).
# It doubles the cost of an update (a 64-seed job: 166 s against 96 s).
defaults:
  - reliable
  - _self_

tag: reliable_batch64
agent:
  minibatch_size: 64
