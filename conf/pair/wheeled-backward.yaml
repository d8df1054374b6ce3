# @package _global_
# +experiment=reliable's job for the wheeled robot's backward task: the reliable config.
defaults:
  - /variant: reliable
  - override /robot: wheeled
  - override /task: backward

tag: reliable  # one row of the held-out study: the experiment is one configuration
