# @package _global_
# Table 1 with one change: each transition stored with its time reversal.
tag: time_reversal
agent:
  symmetry: [time_reversal]
