# @package _global_
# +experiment=reliable's job for the wheeled robot's forward task: the reliable variant without input
# scaling (reliable_no_scaling). Chosen on seeds 0-31 (make ablation): 31/32 seeds >= 0.9 of the
# optimal policy without scaling against 28/32 with it; backward is 32/32 either way and keeps it.
defaults:
  - /variant: reliable_no_scaling
  - override /robot: wheeled
  - override /task: forward

tag: reliable  # one row of the held-out study: the experiment is one configuration
