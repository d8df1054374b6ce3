# @package _global_
# A candidate for +variant=nlink (five links that go forward): the nlink variant with a
# 128/64 network instead of the paper's 50/10, on training seeds 0-7, forward (median fraction of the
# optimal policy / seeds >= 0.9, `+experiment=nlink seed=0 n_seeds=8 task=forward`):
#   nlink, 4 links:                                   0.69 / 4 of 8
#   nlink + 7 heading relabels + time reversal, 4:    0.18 / 0 of 8 (not kept)
#   nlink_wide, 4 links:                              1.12 / 8 of 8
#   nlink, 5 links:                                   0.80 / 1 of 8
#   nlink_wide, 5 links:                              0.91 / 5 of 8
# On held-out seeds 100-109 (make nlink-wide, docs/nlink.md): 4 links forward 10/10, rotate_left 10/10,
# 5 links forward 4/10, rotate_left 10/10 (nlink: 6, 10, 0, 9 of 10); the nlink variant stays the
# default of +experiment=nlink until one variant meets 9 of 10 on all four.
tag: nlink_wide
defaults:
  - nlink
  - _self_

agent:
  hidden: [128, 64]
