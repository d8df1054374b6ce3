# torque3_r4 with gamma 0.996 a decision (0.999 per 0.04 s step): a horizon of one episode
# (1,000 steps) instead of the zoo's ten; the choosing study's other candidate.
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
  # gamma 0.999 per step (0.999^4): a horizon of one episode, 1,000 steps
  - agent.gamma=0.996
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
