# The snapshot before's config (234 +- 28 on the reported seeds after 300,000 steps); the base of
# the candidates of docs/swimmer_v5.md's rounds, and of the chosen torque3_r4_prev_u4.
# DQN on Swimmer-v5 itself (experiments/swimmer_v5.py, the torque_dqn part): Swimmer-v5's own
# 8-number observation, 3 torque levels per joint (-1, 0, 1: 9 actions) held for 4 of its 0.04 s
# steps (0.16 s: about ten decisions per cycle of the oscillator that swims at ~340), 1M env steps a
# seed. The package's state-action Q-network (observation and torques in, one value out) on the
# compiled fast engine, 64/64 units, chosen for speed before training (five seeds of 1M steps in
# about 10 minutes on one core, 2026-12-21; a per-action 256/256 network on the torch engine was
# several times slower a decision, in a probe not kept).
# Chosen on training seeds 0-1 (greedy returns on Swimmer-v5's resets 0-9, never the reported
# 10-19), 200,000 env steps a seed, against torque3_r4_g999 (gamma 0.999 a step):
#   gamma 0.9996 a decision: training returns 236, 233 at 125,000 steps; greedy 247, 245 at 200,000
#   gamma 0.996 a decision:  training returns 201, 133 at 125,000 steps (stopped there)
bins: 3
repeat: 4
env_steps: 1000000
overrides:
  - agent.hidden=[64,64]
  - agent.optimizer=adam
  - agent.lr=0.0003
  - agent.loss=huber
  - agent.double=true
  - agent.scale_inputs=true
  - agent.a_max=1.0
  - agent.a_interval=1.0
  # the zoo's gamma 0.9999 per 0.04 s step, per decision of 4 steps (0.9999^4)
  - agent.gamma=0.9996
  - agent.n_step=8
  - agent.reward_scale=0.01
  - agent.memory_size=100000
  - agent.replay_start=2000
  - agent.minibatch_size=64
  - agent.target_update=500
  - agent.epsilon_schedule=linear
  - agent.epsilon_start=1.0
  - agent.epsilon_min=0.05
  - agent.epsilon_linear_iterations=25000
