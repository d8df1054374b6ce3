# torque3_r4_prev_u4 with 16-step returns instead of 8 (16 decisions: 2.56 s of Swimmer-v5, about 1.6
# periods of the 1.6 s oscillator, instead of 1.28 s). The fourth round's 4-step returns fell to 99 by 800,000 steps
# on seeds 0-3 (stopped there), against 8-step returns' 329: the longer backup was worth much more
# than the bias of returns taken by older policies, so this asks for a longer one still.
base: torque3_r4_prev_u4
overrides:
  - agent.n_step=16
