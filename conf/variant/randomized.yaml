# @package _global_
# Domain randomisation: the reliable config trained on a robot whose joints and camera differ per
# seed and episode (snake_dqn.envs.perturb; evaluations stay on the exact robot). Ranges chosen a priori,
# not tuned: joints 20% slow to 20% fast with jitter up to 0.2 a_max, heading noise up to 0.2 rad.
#   python -m snake_dqn.train +variant=randomized robot=swimmer task=forward n_seeds=8
defaults:
  - reliable
  - _self_

tag: randomized
robot:
  randomize:
    velocity_scale: [0.8, 1.2]
    velocity_noise: [0.0, 0.2]
    pose_noise: [0.0, 0.2]
