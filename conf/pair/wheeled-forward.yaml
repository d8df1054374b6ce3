# @package _global_
# +experiment=reliable's job for the wheeled robot's forward task: the reliable config.
defaults:
  - override /robot: wheeled
  - override /task: forward
  - override /variant: reliable

tag: reliable  # one row of the held-out study: the experiment is one configuration
