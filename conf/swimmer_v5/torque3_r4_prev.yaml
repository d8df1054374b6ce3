# torque3_r4 with the previous action in the observation: Swimmer-v5's 8 numbers and the torque pair
# the last decision held (standard under action repeat; the 8 numbers do not say which torque acts).
base: torque3_r4
previous_action: true
