# torque3_r4_prev_u4 with 4-step returns instead of 8 (0.64 s of Swimmer-v5 instead of 1.28 s): the
# same question as torque3_r4_prev_u4_m50k from the other side. The 100,000-decision memory stays, and
# each return it holds spans half the steps of the older policy that took them.
base: torque3_r4_prev_u4
overrides:
  - agent.n_step=4
