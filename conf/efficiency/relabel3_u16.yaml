# @package _global_
# Sample efficiency: relabel3 with 16 gradient steps per iteration instead of 4 (compute is cheap next
# to a robot's time: 4 s an action).
agent:
  heading_relabels: 3
  memory_size: 20000
  updates_per_iteration: 16

tag: se_relabel3_u16
