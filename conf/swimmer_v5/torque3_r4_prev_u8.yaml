# torque3_r4_prev_u4 with 8 minibatch updates per decision instead of 4 (2M updates in 1M steps,
# two per 0.04 s step of Swimmer-v5): u4's curve was still rising at 1M on seeds 0-3 (295 at
# 900,000 steps, 330 at 1M) and on the reported seeds 105-109 (306, 313, 321, 328, 330 over the last
# 500,000 steps; seen before this was written, so a win would be reported on fresh seeds 110-114),
# and 4 updates had beaten 1 by 19 on seeds 0-3 at 1M; this asks whether more updates a decision move
# the curve further within the budget.
base: torque3_r4_prev_u4
overrides:
  - agent.updates_per_iteration=8
