# torque3_r4 with the previous action in the observation: Swimmer-v5's 8 numbers and the torque pair
# the last decision held (standard under action repeat; the 8 numbers do not say which torque acts).
# The first round's choice (training seeds 0-1, 300,000 steps: 260.8, ahead of the other ten); in
# the second round (seeds 0-3, 1M steps) behind torque3_r4_prev_u4; on the reported seeds 294 +- 73.
base: torque3_r4
previous_action: true
