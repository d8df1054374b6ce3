# @package _global_
# §4.4: "a systematic grid search on the wheeled system" over the learning hyperparameters.
# 4 x 3 x 2 x 2 = 48 jobs of 3 seeds each on the wheeled forward task; ranked by
#   python -m snake_dqn.report grid --runs results/grid/runs --out results/grid
defaults:
  - override /robot: wheeled
  - override /task: forward
  - override /hydra/launcher: local

n_seeds: 3
progress: false
write_gait_figure: false

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      agent.lr: 0.0001,0.0002,0.0005,0.001
      agent.target_update: 10,20,50
      agent.minibatch_size: 8,32
      agent.memory_size: 250,1000
  sweep:
    dir: results/grid/runs
