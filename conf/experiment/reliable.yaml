# @package _global_
# The reliable configuration on all eight robot x task pairs, reported on seeds 100-131: seeds never
# looked at while it was chosen (on seeds 0-31, make ablation). One job per conf/pair/ file: the
# reliable variant (conf/variant/reliable.yaml), except on the wheeled robot: its two rotation tasks
# take reliable_gamma_0.99 (Table 1's discount) and its forward task reliable_no_scaling (inputs not
# scaled), and swimmer forward takes reliable_batch64 (minibatches of 64); the measured reasons are in
# those pair files.
#   python -m snake_dqn.train +experiment=reliable       (make reproduce-reliable)
defaults:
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
      +pair: wheeled-forward,wheeled-backward,wheeled-rotate_left,wheeled-rotate_right,swimmer-forward,swimmer-backward,swimmer-rotate_left,swimmer-rotate_right
  sweep:
    dir: results/reliable/runs
    subdir: ${robot.name}-${task.name}
