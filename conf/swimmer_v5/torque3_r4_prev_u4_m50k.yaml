# torque3_r4_prev_u4 with a replay memory of 50,000 decisions instead of 100,000 (the last 200,000
# env steps). The third round's 250,000 (every decision of the run) ended at 210.7 on seeds 0-3,
# against 100,000's 330.0, seed 0 collapsing after 600,000 steps (to 11): with 8-step returns taken as
# the memory holds them, an older transition's return is the older policy's, and a shorter memory
# keeps fewer of them.
base: torque3_r4_prev_u4
overrides:
  - agent.memory_size=50000
