# torque3_r4_prev_per_action with 256/256 units (rl-baselines3-zoo's width for Swimmer's learners)
# instead of 64/64.
base: torque3_r4_prev_per_action
overrides:
  - +agent.network.hidden=[256,256]
