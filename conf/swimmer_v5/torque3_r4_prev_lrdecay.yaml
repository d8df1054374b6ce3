# torque3_r4_prev with the learning rate decaying linearly to 0 over the run (the `nlink` variant's
# agent.lr_final_fraction=0): at 1M steps its greedy policies still swing from one evaluation to the
# next (held-out seed 103: 338 at 800,000 steps, 168 at 1M); a decaying step keeps the last values.
base: torque3_r4_prev
overrides:
  - agent.lr_final_fraction=0
