# @package _global_
# The goal-conditioned task (snake_dqn.apps.goal_nav, make goal-nav): the reliable config with
# agent.mask_null_actions (choices and the target's max among the actions that move the joints).
# Chosen on training seeds 0-7 (the app's own 40,000 iterations, 50 courses; held out: 100-107):
#   wheeled, reliable:                     7-32 of 50 courses per seed, median 24
#   wheeled, + mask_null_actions:          10-50, median 31 (the failures standing still are gone)
#   swimmer, + mask_null_actions:          50 of 50 on every seed
tag: goal_nav
defaults:
  - reliable
  - _self_

agent:
  mask_null_actions: true
