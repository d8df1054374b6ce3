# @package _global_
# More joints (`make nlink`): the nlink variant on 4- and 5-link swimmers, forward and rotate_left,
# 10 held-out seeds (100-109; the variant was chosen on seeds 0-7), scored against the optimal policy
# of each lattice MDP (snake_dqn.analysis.oracle handles any number of joints). Reports:
#   python -m snake_dqn.report study --runs results/nlink/runs --out results/nlink
#   python -m snake_dqn.report gaits --runs results/nlink/runs --out results/nlink
defaults:
  - /variant: nlink
  - override /robot: swimmer
  - override /hydra/launcher: local

seed: 100
n_seeds: 10
progress: false
write_gait_figure: false
checkpoint_every: 0
tag: nlink_${robot.params.n_links}

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      robot.params.n_links: 4,5
      task: forward,rotate_left
  sweep:
    dir: results/nlink/runs
    subdir: n${robot.params.n_links}-${task.name}
