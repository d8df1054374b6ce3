# torque3_r4 with a 256/256 state-action network instead of 64/64 (as torque3_r2_w256 is to
# torque3_r2): 4-step holds with the wider network.
base: torque3_r4
overrides:
  - agent.hidden=[256,256]
