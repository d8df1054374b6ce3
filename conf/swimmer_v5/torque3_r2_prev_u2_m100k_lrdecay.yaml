# The chosen config's changes on 2-step holds (round 6): torque3_r2 (3 bins held for 2 steps, 0.08 s,
# its discount, returns' span, target period and epsilon kept in time) with the previous action, 2
# updates a decision (one per 0.04 s step, as 4 a decision at 4-step holds), a memory of 100,000
# decisions (the last 200,000 env steps, as 50,000 at 4-step holds) and the learning rate falling
# linearly to 0. Round 1 tried 2-step holds without these and found them behind at 300,000 steps (215
# against 244), but the held-torque oscillator says 2-step holds carry more (314.8 against 242.2 on
# resets 0-4), and the 4-step learner already plateaus near 340.
# Round 6 on seeds 0-3 at 1M: 338.9 (332.5, 338.1, 341.9, 343.0), 0.5 behind round 5's 339.4:
# not chosen (ahead at 300,000 steps, 248.8 against 228.7).
base: torque3_r2
previous_action: true
overrides:
  - agent.updates_per_iteration=2
  - agent.memory_size=100000
  - agent.lr_final_fraction=0
