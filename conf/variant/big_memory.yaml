# @package _global_
# Table 1 with one change: a replay memory holding the whole run (5,000 transitions) instead of 250.
tag: big_memory
agent:
  memory_size: 5000
