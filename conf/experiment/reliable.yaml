# @package _global_
# The reliable config (conf/variant/reliable.yaml) on all eight robot x task pairs, reported on seeds
# 100-131: seeds never looked at while the config was chosen (on seeds 0-31, make ablation).
#   python -m snake_dqn.train +experiment=reliable       (make reproduce-reliable)
defaults:
  - /variant: reliable
  - override /hydra/launcher: local

seed: 100
n_seeds: 32
progress: false
write_gait_figure: false
checkpoint_every: 0

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      robot: wheeled,swimmer
      task: forward,backward,rotate_left,rotate_right
  sweep:
    dir: results/reliable/runs
    subdir: ${robot.name}-${task.name}
