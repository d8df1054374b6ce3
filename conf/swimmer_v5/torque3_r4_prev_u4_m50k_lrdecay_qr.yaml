# The reported torque3_r4_prev_u4_m50k_lrdecay with QR-DQN's quantile head and quantile Huber loss
# (snake_dqn/algorithms/qr_dqn.py, the torch engine) in place of the mean and the Huber loss:
# configs differing in hold, memory and batch ended at 334-339 on seeds 0-3 (rounds 6-7), a plateau
# none of those changes lifted; a distributional head changes what is learned, not how often.
# Round 8 on seeds 0-3: stopped at 500,000 steps at 173.0 (326.1, 23.6, 12.2, 330.1), behind the
# chosen config's 310.1 there and at every evaluation before, two seeds collapsed: not chosen.
base: torque3_r4_prev_u4_m50k_lrdecay
overrides:
  - agent.engine=torch
  - "agent.learner={_target_: snake_dqn.algorithms.qr_dqn.QRDQNLearner, n_quantiles: 25, kappa: 1.0}"
