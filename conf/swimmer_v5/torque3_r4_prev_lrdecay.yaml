# torque3_r4_prev with the learning rate decaying linearly to 0 over the run (the `nlink` variant's
# agent.lr_final_fraction=0): at 1M steps its greedy policies still swing from one evaluation to the
# next (reported seed 103 of 100-104: 338 at 800,000 steps, 168 at 1M; written after seeing it, which
# is why the config chosen in this round is reported on seeds 105-109); a decaying step keeps the last values.
base: torque3_r4_prev
overrides:
  - agent.lr_final_fraction=0
