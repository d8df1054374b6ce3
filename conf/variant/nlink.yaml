# @package _global_
# More joints (robot.params.n_links 4 or 5: 26 or 80 actions, lattices of 27 or 81 joint states): the
# reliable config with the changes measured on 4-link swimmer forward, seeds 0-7 (README, "More
# joints"; median fraction of the optimal policy / seeds >= 0.9):
#   reliable as it is, 5,000 iterations (seeds 0-9):                  0.23 / 0 of 10
#   agent.episodes 40 (20,000 iterations), agent.memory_size 20000,
#     agent.epsilon_decay 0.99988 (epsilon reaches 0.1 near 19,000):  0.68 / 4 of 8
#   + agent.mask_null_actions (the failures sat on an action that
#     pins every joint it drives, repeated forever):                  0.93 / 4 of 8
#   + agent.lr_final_fraction 0 (the rest flipped between the gait
#     and a two-state back-and-forth from one evaluation to the next): 0.98 / 5 of 8
# Not kept: 8 updates per iteration (0.89 / 4 of 8), a 128/64 network (0.23 / 3 of 8).
tag: nlink
defaults:
  - reliable
  - _self_

agent:
  episodes: 40
  memory_size: 20000
  epsilon_decay: 0.99988
  mask_null_actions: true
  lr_final_fraction: 0.0
