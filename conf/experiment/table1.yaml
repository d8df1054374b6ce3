# @package _global_
# Table 1 / Fig. 4: all eight robot x task trainings with Table 1's hyperparameters and §5.1's
# t_interval, n_seeds seeds in lockstep per job, two jobs at a time on the local cores.
#   python -m snake_dqn.train +experiment=table1 [n_seeds=5]
defaults:
  - override /hydra/launcher: local

n_seeds: 5
progress: false

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      robot: wheeled,swimmer
      task: forward,backward,rotate_left,rotate_right
  sweep:
    dir: results/table1/runs
    subdir: ${robot.name}-${task.name}
