# @package _global_
# The authors' runner's settings (conf/variant/released_code.yaml) on all eight robot x task pairs.
#   python -m snake_dqn.train +experiment=released_code [n_seeds=8]
defaults:
  - /variant: released_code
  - override /hydra/launcher: local

n_seeds: 8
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
    dir: results/released_code/runs
    subdir: ${tag}/${robot.name}-${task.name}
