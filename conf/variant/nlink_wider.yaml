# @package _global_
# A candidate for five links forward: nlink_wide with a 256/128 network instead of 128/64. Chosen on
# training seeds 0-7, 5-link forward (`python -m snake_dqn.train +variant=nlink_wide robot=swimmer
# robot.params.n_links=5 task=forward seed=0 n_seeds=8 [change]`; fraction of the optimal policy per
# seed, median / seeds >= 0.9), one change at a time on nlink_wide (0.91 / 5 of 8 in docs/nlink.md):
#   agent.n_step 3:                     0.71 / 0 of 8 (not kept)
#   agent.gamma 0.95:                   0.93 / 5 of 8 (not kept: no seed more)
#   agent.hidden [256, 128]:            0.99 / 6 of 8 (this variant; about 3x the wall time of
#                                       128/64: 2,170 s for the 8 seeds, against 676 s for gamma 0.95)
# Seed 2 stays at 0.20-0.22 with the discount and with this network. Held out (seeds 100-109,
# docs/nlink.md): 5 links forward 8/10 (nlink_wide 4/10), 4 links forward 8/10 (nlink_wide 10/10),
# rotate_left 10/10 at 4 and 5 links (nlink_wide 10/10); not the default of +experiment=nlink.
tag: nlink_wider
defaults:
  - nlink_wide
  - _self_

agent:
  hidden: [256, 128]
