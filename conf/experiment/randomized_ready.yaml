# @package _global_
# Domain randomisation on robot_ready's jobs: conf/ready/ (reliable's job with the
# sample-efficient change and agent.mask_null_actions) trained on a robot whose joints and camera differ
# per seed and episode, the ranges of +variant=randomized (joints 0.8-1.2 times as fast, jitter up to
# 0.2 a_max, heading noise up to 0.2 rad); evaluations stay on the exact robot. The three tasks the
# robustness curves measure. `make robustness` runs it on held-out seeds 100-131 (seed=0: the seeds
# it is chosen on).
#   python -m snake_dqn.train +experiment=randomized_ready [seed=0]
defaults:
  - override /hydra/launcher: local

seed: 100
n_seeds: 32
progress: false
write_gait_figure: false
checkpoint_every: 0

robot:
  randomize:
    velocity_scale: [0.8, 1.2]
    velocity_noise: [0.0, 0.2]
    pose_noise: [0.0, 0.2]

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +ready: swimmer-forward,swimmer-rotate_left,wheeled-forward
      tag: randomized_ready  # an override: after the ready file's own tag
  sweep:
    dir: results/robustness/randomized_ready
    subdir: ${robot.name}-${task.name}
