# @package _global_
# §5.2 / Fig. 5: how fast the swimmer learns to move forward for each t_interval (seconds per action).
# 20,000 iterations (M = 40) instead of Table 1's 5,000, so the small t_intervals have a chance.
#   python -m snake_dqn.train +experiment=tinterval [n_seeds=5]
defaults:
  - override /robot: swimmer
  - override /task: forward
  - override /hydra/launcher: local

n_seeds: 5
progress: false
write_gait_figure: false
agent:
  episodes: 40

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      robot.t_interval: 1,2,4,8
  sweep:
    dir: results/tinterval/runs
    subdir: t_interval=${robot.t_interval}
