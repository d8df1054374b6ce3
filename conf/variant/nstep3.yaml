# @package _global_
# Table 1 with one change: three-step returns.
tag: nstep3
agent:
  n_step: 3
