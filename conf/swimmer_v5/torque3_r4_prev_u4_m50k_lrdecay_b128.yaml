# torque3_r4_prev_u4_m50k_lrdecay with minibatches of 128 decisions instead of 64 (round 6): the
# chosen config's four seeds sit at 312-348 from 700,000 steps on and its reported seeds at 336-344 at
# 1M, a plateau under 360; twice the samples an update halve the variance of each gradient step at
# the same learning rate and the same 4 updates a decision. The question left open by round 5
# ("a larger minibatch"); it costs about twice the update time.
# Round 6 on seeds 0-3 at 1M: 334.1 (320.6, 327.2, 347.4, 341.3), behind round 5's 339.4: not chosen.
base: torque3_r4_prev_u4_m50k_lrdecay
overrides:
  - agent.minibatch_size=128
