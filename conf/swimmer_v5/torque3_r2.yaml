# torque3_r4 with each torque pair held for 2 of Swimmer-v5's 0.04 s steps instead of 4 (0.08 s a
# decision, twice the decisions per episode): the held-torque oscillator carries 315 with 3 bins at 2
# steps against 242 at 4 (docs/swimmer_v5.md, the action-set probe). Everything measured in time is
# kept in time: the discount per 0.04 s step (0.9999), the n-step backup (1.28 s), the memory (the
# last 400,000 env steps), the start of replay, the target's period (2,000 env steps) and epsilon's
# decay (the first 100,000 env steps); so the change is the action set's hold alone.
base: torque3_r4
repeat: 2
overrides:
  # the zoo's gamma 0.9999 per 0.04 s step, per decision of 2 steps (0.9999^2)
  - agent.gamma=0.9998
  # 16 decisions of 2 steps: the 1.28 s backup torque3_r4's 8 decisions of 4 steps reach
  - agent.n_step=16
  - agent.memory_size=200000
  - agent.replay_start=4000
  - agent.target_update=1000
  - agent.epsilon_linear_iterations=50000
