# @package _global_
# The goal-conditioned task (snake_dqn.apps.goal_nav, make goal-nav): the reliable config with
# agent.mask_null_actions (choices and the target's max among the actions that move the joints) and
# a wider network, 128/64 units: the policy maps the joint angles and the goal's distance and bearing
# to a gait and its steering, a larger function than one gait. Chosen on training seeds 0-7 (the
# app's 40,000 iterations, 50 courses, 2,000 actions a course; held out: seeds 100-107), courses
# with all 5 waypoints per seed:
#   wheeled, reliable:                                   7-32 of 50, median 24
#   wheeled, + mask_null_actions:                       10-50, median 31 (none left standing still)
#     + gamma 0.97:                                      0-29, median 13.5 (not kept)
#     + 100,000 iterations:                             17-47, median 34 (not kept: 2.5x the time)
#   wheeled, + mask + hidden [128, 64]:                 30-50, median 46 (kept)
#     + 8 updates per iteration:                        38-48, median 44.5 (not kept)
#     hidden [256, 128] instead:                        38-50, median 47 (not kept: 3x the time)
#   swimmer, + mask_null_actions:                       50 of 50 on every seed
#   swimmer, + mask + hidden [128, 64]:                 48-50, median 50 (the variant: one for both)
# The app's goal_features (how the goal is seen; not a key of this config): make goal-nav passes
# cos_sin, chosen on the same seeds with this variant (wheeled, courses per seed):
#   bearing (distance, bearing angle; the app's default):  24-50, median 42.5
#   xy (the goal in the heading's frame):                   37-47, median 42
#   cos_sin (distance, cosine and sine of the bearing):     33-50, median 47.5 (kept)
tag: goal_nav
defaults:
  - reliable
  - _self_

agent:
  mask_null_actions: true
  hidden: [128, 64]
