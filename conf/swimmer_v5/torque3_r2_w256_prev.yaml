# torque3_r2_w256 with the previous action in the observation: Swimmer-v5's 8 numbers and the torque
# pair the last decision held (standard under action repeat; the 8 numbers do not say which torque
# acts on the joints).
base: torque3_r2_w256
previous_action: true
