# @package _global_
# NOT the paper's settings: Table 1 with two changes, each for a measured reason (README, "A better
# configuration"). With Table 1's values no seed of any task learns a moving gait in 5,000 iterations.
#   agent.lr 0.0002 -> 0.001: after 5,000 RMSprop steps of 2e-4, losses/q_values is still about -10
#     where the returns it estimates are of order 100 (rewards of order 1 over the 1/(1 - gamma) = 100
#     steps gamma weighs), so the greedy policy is still mostly the initial weights' when epsilon
#     bottoms out. The grid search (make grid-search) ranks lr = 1e-3 first as well.
#   agent.target_update 20 -> 100: with the larger steps, a target that moves every 20 iterations
#     chases itself; 100 keeps it still for a few evaluation periods.
#   python -m snake_dqn.train +experiment=table1_tuned
defaults:
  - table1

agent:
  lr: 0.001
  target_update: 100

hydra:
  sweep:
    dir: results/table1_tuned/runs
