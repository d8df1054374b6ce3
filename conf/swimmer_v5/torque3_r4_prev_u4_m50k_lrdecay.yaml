# torque3_r4_prev_u4_m50k with the learning rate falling linearly to 0 over the run: the shorter
# memory learned fastest of the fourth round (322.0 at 600,000 steps on seeds 0-3, against the chosen
# config's 307.0) and then lost seeds by 120-175 between evaluations; round 2's decay to 0 held the
# seeds together (316-334 at 1M). This asks whether the two together keep the early gain.
# The one reported (experiments/swimmer_v5.py's TORQUE_CONFIG): round 5's winner on seeds 0-3 at 1M,
# 339.4 (334, 346, 334, 344) against torque3_r4_prev_u4's 330.0; on the fresh seeds 110-114: 341 +- 3.
base: torque3_r4_prev_u4_m50k
overrides:
  - agent.lr_final_fraction=0
