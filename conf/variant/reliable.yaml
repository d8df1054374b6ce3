# @package _global_
# The reliable config: still DQN with the 5-input 50/10 Q-network and Algorithm 1's loop, 5,000
# iterations. Each change with its measured reason (README, "What learns"; the study in
# docs/results/ablation/ takes each one out again):
#   agent.gamma 0.99 -> 0.9, task.c2 10 -> 1, task.c3 1 -> 0: the optimal policy of that discounted
#     task reaches 1.00-1.04 of the paper's optimum on all eight tasks (snake_dqn.analysis.oracle), while its
#     values need ~10x fewer backups to converge. c2 = 10 with gamma 0.9 costs wheeled rotate_right 40%
#     (its best gait has a zero-rotation step that P0 charges); c3 = 0 drops Eq. 9's kinked heading
#     band, which the swimmer's optimal forward gait crosses every cycle (theta swings +-1.2 rad).
#   agent.reward_scale 0.1, agent.optimizer adam at agent.lr 1e-3, agent.scale_inputs: Q* of order 1-5
#     that the optimizer can reach in 5,000 iterations, inputs on one scale.
#   agent.double, agent.updates_per_iteration 4, agent.memory_size 5000, agent.minibatch_size 32:
#     even supervised regression onto Q* itself needs ~20,000 steps of batch 8 to rank the actions
#     right; a memory of the whole run keeps every lattice state and heading in the batches.
# The yardstick is always the optimum of the paper's task (gamma 0.99, Table 1's weights, §5.1's
# t_interval): the gaits are measured, not this config's own score.
tag: reliable
agent:
  gamma: 0.9
  reward_scale: 0.1
  optimizer: adam
  lr: 0.001
  scale_inputs: true
  double: true
  updates_per_iteration: 4
  memory_size: 5000
  minibatch_size: 32
task:
  c2: 1.0
  c3: 0.0
