# @package _global_
# Which of the released code's differences carry its learning: released_code with one of them taken
# back at a time, on the task the paper's claim rests on (swimmer forward).
#   python -m snake_dqn.train +experiment=released_code_parts [n_seeds=8]
defaults:
  - override /robot: swimmer
  - override /task: forward
  - override /hydra/launcher: local

n_seeds: 8
progress: false
write_gait_figure: false
checkpoint_every: 0
robot:
  params:
    reference_link: middle  # the runner's swimmer frame, as in conf/released/swimmer-forward.yaml

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +variant: released_narrow,released_minibatch,released_t_interval_4,released_random_start,released_table1_memory,released_table1_rewards
  sweep:
    dir: results/released_code/runs
    subdir: ${tag}/${robot.name}-${task.name}
