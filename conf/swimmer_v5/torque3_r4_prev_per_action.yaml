# torque3_r4_prev with a per-action head (observation in, one value per torque pair out: Mnih et
# al.'s form, snake_dqn/networks/per_action.py) on the torch engine, 64/64 units, instead of the
# state-action network (observation and torques in, one value out).
base: torque3_r4_prev
overrides:
  - agent.engine=torch
  - +agent.network._target_=snake_dqn.networks.per_action_mlp
