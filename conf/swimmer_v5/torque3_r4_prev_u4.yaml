# torque3_r4_prev with 4 minibatch updates per decision instead of 1: one update per 0.04 s step of
# Swimmer-v5, the rate of the zoo's SAC and TD3 (1M updates in 1M steps; torque3_r4 makes 250,000).
# The choice of rounds 1-2, reported on seeds 105-109 (the base of round 5's reported
# torque3_r4_prev_u4_m50k_lrdecay): the highest mean greedy return at
# 1M steps on training seeds 0-3 (resets 0-9) of the second round, 330.0 (338, 303, 343, 336),
# against torque3_r4_prev_u4_lrdecay 327.6, torque3_r4_prev 310.6, torque3_r4_prev_lrdecay 307.6,
# torque3_r4_prev_per_action 83.6 (docs/swimmer_v5.md); still ahead after rounds 3 and 4 (five changes
# on it, the best 305.2: 8 updates a decision). On the reported seeds 105-109: 330 +- 8
# (on 100-104, seen while the second round was designed: 329 +- 15).
base: torque3_r4_prev
overrides:
  - agent.updates_per_iteration=4
