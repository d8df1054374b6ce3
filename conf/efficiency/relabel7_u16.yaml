# @package _global_
# relabel7_u16_reversal without the time reversal, for a delayed robot (task.latency): the heading
# relabels hold under latency (the pending actions are joint velocities, which a heading leaves alone;
# tested in tests/test_delay.py), a time reversal does not (the reverse action would have had to be
# chosen k steps earlier). 7 other headings, 16 gradient steps per iteration, a memory of the run.
agent:
  heading_relabels: 7
  memory_size: 80000
  updates_per_iteration: 16

tag: se_relabel7_u16
