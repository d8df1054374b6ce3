# @package _global_
# Table 1 with one change: one gradient step per minibatch sample (the released code's rule).
tag: per_sample
agent:
  update: per_sample
