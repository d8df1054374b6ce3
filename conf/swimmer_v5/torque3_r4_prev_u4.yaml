# torque3_r4_prev with 4 minibatch updates per decision instead of 1: one update per 0.04 s step of
# Swimmer-v5, the rate of the zoo's SAC and TD3 (1M updates in 1M steps; torque3_r4 makes 250,000).
base: torque3_r4_prev
overrides:
  - agent.updates_per_iteration=4
