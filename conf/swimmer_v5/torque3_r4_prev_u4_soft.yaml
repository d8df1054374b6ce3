# torque3_r4_prev_u4 with a soft (Polyak) target instead of a copy every 500 decisions: after each
# decision the target moves 0.005 of the way to the network (a time constant of 200 decisions, 800
# env steps; the zoo's SAC and TD3 move theirs 0.005 per update, four times as often as here, with 4
# updates a decision). The chosen config's seeds move by up to
# 108 from one evaluation to the next; a target that never jumps is the usual remedy.
base: torque3_r4_prev_u4
overrides:
  - agent.target_update=1
  - agent.target_tau=0.005
