# torque3_r2 with a 256/256 state-action network (rl-baselines3-zoo's width for Swimmer's learners)
# instead of 64/64: at 2-step holds the 64/64 network's greedy policies swing between evaluations
# (choosing seeds 0-1) and stay below the held-torque oscillator the action set carries (315).
base: torque3_r2
overrides:
  - agent.hidden=[256,256]
