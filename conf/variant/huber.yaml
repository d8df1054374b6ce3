# @package _global_
# Table 1 with one change: Huber loss (delta 1) instead of the squared TD error.
tag: huber
agent:
  loss: huber
