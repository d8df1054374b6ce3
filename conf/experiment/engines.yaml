# @package _global_
# The engines study: the reliable config on the fast engine (hand-written numpy passes) and on the
# torch engine (autograd, torch.optim), and two networks of your own on the torch engine (LayerNorm;
# the standard per-action head), all eight robot x task pairs, seeds 0-31 (make engines).
#   python -m snake_dqn.train +experiment=engines
defaults:
  - override /hydra/launcher: local

n_seeds: 32
seed: 0
progress: false
write_gait_figure: false
checkpoint_every: 0
eval_every: 500

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +variant: reliable,reliable_torch,reliable_layernorm,reliable_per_action
      robot: wheeled,swimmer
      task: forward,backward,rotate_left,rotate_right
  sweep:
    dir: results/engines/runs
    subdir: ${tag}/${robot.name}-${task.name}
