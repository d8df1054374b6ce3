# @package _global_
# Latency as a task: +experiment=reliable's eight jobs (conf/pair/) with the action
# chosen at step t run at step t + k, k = 1 and 2 (conf/latency/: task.latency), delay-aware (the
# observation carries the k pending actions: the delay MDP) and delay-unaware (the robot's state
# alone), each its own tag. Scored against the delay-free optimal policy over the same evaluation.
# `make latency` runs it on held-out seeds 100-131 (seed=0: the seeds configurations are chosen on).
#   python -m snake_dqn.train +experiment=latency [seed=0] [+latency=aware_k1]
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
      +latency: aware_k1,aware_k2,unaware_k1,unaware_k2,aware_k1_10k,aware_k2_10k
  sweep:
    dir: results/latency/runs
    subdir: ${tag}/${robot.name}-${task.name}
