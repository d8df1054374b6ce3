# @package _global_
# Sample efficiency: +experiment=reliable's eight jobs (conf/pair/) with a change of
# conf/efficiency/ on top, evaluated every 50 iterations so that `report efficiency` reads each seed's
# iterations to 0.9 of the optimal policy and the share of seeds at 0.9 at 500-5,000 iterations.
# The candidates are compared on seeds 0-31 (seed=0, 2,000 iterations: agent.episodes=4); the chosen
# one runs on held-out seeds 100-131 beside the baseline (`make sample-efficient`).
# Chosen: relabel7_u16_reversal, on seeds 0-31 the most seeds at 0.9 at 1,000 iterations summed over
# the eight tasks (7.56 of 8; relabel3_u16 7.38, relabel3 5.66, base 4.12) and at 500 (7.19; 6.41,
# 2.19, 1.56)
# (docs/results/sample_efficient_choice/efficiency.md).
#   python -m snake_dqn.train +experiment=sample_efficient [seed=0 agent.episodes=4] [+efficiency=relabel3]
defaults:
  - override /hydra/launcher: local

seed: 100
n_seeds: 32
eval_every: 50
progress: false
write_gait_figure: false
checkpoint_every: 0

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +pair: wheeled-forward,wheeled-backward,wheeled-rotate_left,wheeled-rotate_right,swimmer-forward,swimmer-backward,swimmer-rotate_left,swimmer-rotate_right
      +efficiency: base,relabel7_u16_reversal
  sweep:
    dir: results/sample_efficient/runs
    subdir: ${tag}/${robot.name}-${task.name}
