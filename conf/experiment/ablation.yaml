# @package _global_
# The study of DQN's parts (`make ablation`): every configuration of conf/variant/ on all eight
# robot x task pairs, 32 seeds per cell in lockstep (seeds 0-31: the seeds configurations are chosen
# on), 5,000 iterations each. Scored against the optimal policy (snake_dqn/oracle.py) by
#   python -m snake_dqn.report study --runs results/ablation/runs --out results/ablation
# The released_code row is not here: its 15,050-unit layer costs about 150 s per seed and task on one
# core (make released-code runs it on fewer seeds).
defaults:
  - override /hydra/launcher: local

n_seeds: 32
seed: 0
progress: false
write_gait_figure: false
checkpoint_every: 0

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +variant: VARIANTS
      robot: wheeled,swimmer
      task: forward,backward,rotate_left,rotate_right
  sweep:
    dir: results/ablation/runs
    subdir: ${tag}/${robot.name}-${task.name}
