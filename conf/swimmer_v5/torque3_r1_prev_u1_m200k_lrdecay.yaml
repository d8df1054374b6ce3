# The chosen config's changes on 1-step holds (round 7): torque3_r1 (3 bins held for one 0.04 s step,
# its discount, returns' span, target period and epsilon kept in time) with the previous action, one
# update a decision (one per 0.04 s step, as 4 a decision at 4-step holds), a memory of 200,000
# decisions (the last 200,000 env steps, as 50,000 at 4-step holds) and the learning rate falling
# linearly to 0. The held-torque oscillator carries the most with 3 bins held for one step (342.2 on
# resets 0-4, against 314.8 at 2 steps and 242.2 at 4), and round 6's 2-step holds with these changes
# ended level with the 4-step ones (338.9 against 339.4) where round 1's had been behind.
# Round 7 on seeds 0-3: stopped at 700,000 steps at 207.6 (299.6, 36.3, 292.6, 202.0), behind the
# chosen config at every evaluation: not chosen.
base: torque3_r1
previous_action: true
overrides:
  - agent.updates_per_iteration=1
  - agent.memory_size=200000
  - agent.lr_final_fraction=0
