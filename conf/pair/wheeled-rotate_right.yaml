# @package _global_
# +experiment=reliable's job for the wheeled robot's rotate_right task: the reliable_gamma_0.99 config.
defaults:
  - /variant: reliable_gamma_0.99
  - override /robot: wheeled
  - override /task: rotate_right

tag: reliable  # one row of the held-out study: the experiment is one configuration
