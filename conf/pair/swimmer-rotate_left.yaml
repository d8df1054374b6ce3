# @package _global_
# +experiment=reliable's job for the swimmer robot's rotate_left task: the reliable config.
defaults:
  - /variant: reliable
  - override /robot: swimmer
  - override /task: rotate_left

tag: reliable  # one row of the held-out study: the experiment is one configuration
