# torque3_r2 with the learning rate decaying linearly to 0 over the run (the `nlink` variant's
# agent.lr_final_fraction=0): at 2-step holds the greedy policies swing between evaluations
# (choosing seeds 0-1); a decaying step keeps the last values instead of moving them on.
base: torque3_r2
overrides:
  - agent.lr_final_fraction=0
