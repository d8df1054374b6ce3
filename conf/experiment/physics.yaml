# @package _global_
# MuJoCo as the physical robot (`make physics`): the reliable config on both robots' four tasks,
# 10 held-out seeds (100-109), trained on the kinematic robot and in MuJoCo (robot.backend), then
#   python -m snake_dqn.apps.transfer kinematic=results/physics/runs/kinematic \
#       mujoco=results/physics/runs/mujoco out=results/physics
defaults:
  - override /hydra/launcher: local

seed: 100
n_seeds: 10
progress: false
write_gait_figure: false
checkpoint_every: 0

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +pair: wheeled-forward,wheeled-backward,wheeled-rotate_left,wheeled-rotate_right,swimmer-forward,swimmer-backward,swimmer-rotate_left,swimmer-rotate_right
      robot.backend: kinematic,mujoco
  sweep:
    dir: results/physics/runs
    subdir: ${robot.backend}/${robot.name}-${task.name}
