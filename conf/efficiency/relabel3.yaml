# @package _global_
# Sample efficiency: each transition also stored at 3 other headings (agent.heading_relabels: the
# kinematic snake is SE(2)-invariant, the env's reward recomputed for the rotated displacement), in a
# memory that holds the whole run's 4 x 5,000 transitions.
agent:
  heading_relabels: 3
  memory_size: 20000

tag: se_relabel3
