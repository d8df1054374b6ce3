# @package _global_
# Domain randomisation against the exact robot's training (`make robustness`): the randomized variant
# on held-out seeds 100-131, the tasks the robustness curves measure.
defaults:
  - /variant: randomized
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
      robot: swimmer,wheeled
      task: forward,rotate_left
  sweep:
    dir: results/robustness/randomized
    subdir: ${robot.name}-${task.name}
