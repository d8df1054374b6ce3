# @package _global_
# NOT the paper's settings: Table 1 with two changes, each for a measured reason (README, "A better
# configuration"). With Table 1's values no seed of any task learns a moving gait in 5,000 iterations.
#   agent.lr 0.0002 -> 0.001: in 5,000 RMSprop steps of 2e-4 the Q-values stay an order of magnitude
#     short of the returns they must represent (losses/q_values about -10 against returns of about
#     -200), so the greedy policy is still set by the random initial weights when epsilon bottoms out.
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
