# @package _global_
# The two algorithm plugins beside the reliable config's DQN: QR-DQN (conf/variant/qr_dqn.yaml) and
# Munchausen-DQN (conf/variant/munchausen.yaml), each the reliable config on the torch engine with its
# own learner, all eight robot x task pairs, seeds 0-31 (make algorithms).
#   python -m snake_dqn.train +experiment=algorithms
defaults:
  - override /hydra/launcher: local

n_seeds: 32
seed: 0
progress: false
write_gait_figure: false
checkpoint_every: 0
eval_every: 500

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      robot: wheeled,swimmer
      task: forward,backward,rotate_left,rotate_right
      +variant: reliable,qr_dqn,munchausen
  sweep:
    dir: results/algorithms/runs
    subdir: ${tag}/${robot.name}-${task.name}
