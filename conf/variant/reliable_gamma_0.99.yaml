# @package _global_
# reliable with Table 1's discount (gamma 0.99), the choice for the wheeled robot's rotation tasks
# in +experiment=reliable. Chosen on seeds 0-31 (make ablation, row reliable_no_gamma, which is this
# config): wheeled rotate_right 19/32 seeds >= 0.9 of the optimal policy with gamma 0.9 -> 29/32 with
# 0.99, rotate_left 32/32 either way; on the other six tasks 0.99 is as good or worse (swimmer forward
# 30 -> 20, wheeled forward 28 -> 18 of 32), so they keep gamma 0.9.
defaults:
  - reliable
  - _self_

tag: reliable_gamma_0.99
agent:
  gamma: 0.99
