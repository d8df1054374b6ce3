# torque3_r4 with 5 torque levels per joint (-1, -0.5, 0, 0.5, 1: 25 actions): the held-torque
# oscillator carries 291 with 5 bins at 4 steps against 242 with 3 (docs/swimmer_v5.md).
base: torque3_r4
bins: 5
