# @package _global_
# +experiment=reliable's job for the swimmer robot's forward task: the reliable variant with
# minibatches of 64 (reliable_batch64). Chosen on seeds 0-95 (conf/variant/reliable_batch64.yaml):
# 91/96 seeds >= 0.9 of the optimal policy against 87/96 with reliable's 32. Chosen after the held-out
# seeds 100-131 had scored reliable itself on this task (26/32): the README says so beside the result.
defaults:
  - /variant: reliable_batch64
  - override /robot: swimmer
  - override /task: forward

tag: reliable  # one row of the held-out study: the experiment is one configuration
