# torque3_r4_prev_u4 with the learning rate decaying linearly to 0 over the run (as
# torque3_r4_prev_lrdecay is to torque3_r4_prev): the two changes of the second round together.
base: torque3_r4_prev_u4
overrides:
  - agent.lr_final_fraction=0
