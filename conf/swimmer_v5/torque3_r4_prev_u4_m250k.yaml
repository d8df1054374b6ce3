# torque3_r4_prev_u4 with a replay memory of 250,000 decisions instead of 100,000: every decision
# of the 1M-step run (250,000 of 4 steps) stays in memory, where 100,000 hold the last 400,000 env
# steps. It asks whether the collapses seen late in some runs (seed 103 on the round-1 choice: 338
# at 800,000 steps, 168 at 1M) come from the memory forgetting the early, varied strokes.
base: torque3_r4_prev_u4
overrides:
  - agent.memory_size=250000
