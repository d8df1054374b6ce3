# @package _global_
# The study of DQN's parts (`make ablation`): every configuration of conf/variant/ on all eight
# robot x task pairs, 32 seeds per cell in lockstep (seeds 0-31: the seeds configurations are chosen
# on), 5,000 iterations each. Scored against the optimal policy (snake_dqn/analysis/oracle.py) by
#   python -m snake_dqn.report study --runs results/ablation/runs --out results/ablation
# The mirror map holds for the swimmer only, so `make ablation` runs +variant=mirror robot=swimmer
# as a second sweep into the same folder. The released_code row is not here: its 15,050-unit layer
# costs 25-33 s per seed and task on one core; `make released-code SEEDS=32` runs it, and the study's
# table reads those runs, copied into results/ablation/runs by make ablation when they exist.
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
      +variant: table1,table1_tuned,per_sample,replay_ratio4,adam,huber,double,nstep3,scaled_inputs,big_memory,target100,polyak,eps_linear,reward_scale,lr_1e-3,time_reversal,fixed_start,gamma_0.9,c2_1,c3_0,reliable,reliable_no_gamma,reliable_no_c2,reliable_no_c3,reliable_no_scaling,reliable_no_adam,reliable_no_reward_scale,reliable_no_double,reliable_no_replay_ratio,reliable_no_big_memory,reliable_no_big_batch
      robot: wheeled,swimmer
      task: forward,backward,rotate_left,rotate_right
  sweep:
    dir: results/ablation/runs
    subdir: ${tag}/${robot.name}-${task.name}
