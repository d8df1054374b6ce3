# @package _global_
# Sample efficiency: 7 other headings and each transition's time reversal (agent.symmetry: the
# driftless robot retraces its path under -a), 16 gradient steps per iteration, a memory of the whole
# run's 16 x 5,000 transitions.
agent:
  heading_relabels: 7
  symmetry: [time_reversal]
  memory_size: 80000
  updates_per_iteration: 16

tag: se_relabel7_u16_reversal
