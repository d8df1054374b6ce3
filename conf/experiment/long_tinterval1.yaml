# @package _global_
# The paper's long run (§5.2, Fig. 5 black gait): swimmer forward, t_interval = 1 s, about 2M iterations
# (M = 4,000 episodes of T = 500). Not part of CI; see the README for its measured wall time.
#   python -m snake_dqn.train +experiment=long_tinterval1
defaults:
  - override /robot: swimmer
  - override /task: forward

robot:
  t_interval: 1.0
agent:
  episodes: 4000
seed: 0
eval_every: 10000
checkpoint_every: 100000
log_every: 1000

hydra:
  run:
    dir: results/long_run
