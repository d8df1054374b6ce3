# torque3_r2 with each torque pair held for 1 step (0.04 s a decision, every step Swimmer-v5 has):
# the held-torque oscillator carries 342 with 3 bins at 1 step against 315 at 2 (docs/swimmer_v5.md).
# Everything measured in time kept in time: gamma 0.9999 a decision, 32-step returns (1.28 s), the
# memory the last 400,000 steps, the target's period and epsilon's decay in env steps.
base: torque3_r2
repeat: 1
overrides:
  - agent.gamma=0.9999
  - agent.n_step=32
  - agent.memory_size=400000
  - agent.replay_start=8000
  - agent.target_update=2000
  - agent.epsilon_linear_iterations=100000
