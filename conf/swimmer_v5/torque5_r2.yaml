# torque3_r2 with 5 torque levels per joint (-1, -0.5, 0, 0.5, 1: 25 actions): the held-torque
# oscillator carries 333 with 5 bins at 2 steps against 315 with 3 (docs/swimmer_v5.md, the
# action-set probe). Everything else as torque3_r2 (each setting kept in time from torque3_r4).
base: torque3_r2
bins: 5
