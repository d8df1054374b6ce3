# @package _global_
# Gaits a robot can use: +experiment=reliable's eight jobs with the changes of conf/ready/
# on top, scored at the start shape, from every start of the lattice and 8 random starts off it, and
# every 50 iterations for the share of seeds at 0.9 within 1,000 iterations. Chosen on seeds 0-31
# (seed=0), reported on held-out seeds 100-131 (make robot-ready).
#   python -m snake_dqn.train +experiment=robot_ready [seed=0]
defaults:
  - override /hydra/launcher: local

seed: 100
n_seeds: 32
eval_every: 50
eval_off_lattice_starts: 8
progress: false
write_gait_figure: false
checkpoint_every: 0

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +ready: wheeled-forward,wheeled-backward,wheeled-rotate_left,wheeled-rotate_right,swimmer-forward,swimmer-backward,swimmer-rotate_left,swimmer-rotate_right
  sweep:
    dir: results/robot_ready/runs
    subdir: ${tag}/${robot.name}-${task.name}
