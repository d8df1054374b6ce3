# @package _global_
# The authors' runner's settings on all eight robot x task pairs: one job per conf/released/ file,
# conf/variant/released_code.yaml with the runner's reward weights for that task and, on the swimmer,
# the runner's middle-link frame.
#   python -m snake_dqn.train +experiment=released_code [n_seeds=8]
defaults:
  - override /hydra/launcher: local

n_seeds: 8
progress: false
write_gait_figure: false
checkpoint_every: 0

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +released: wheeled-forward,wheeled-backward,wheeled-rotate_left,wheeled-rotate_right,swimmer-forward,swimmer-backward,swimmer-rotate_left,swimmer-rotate_right
  sweep:
    dir: results/released_code/runs
    subdir: ${tag}/${robot.name}-${task.name}
