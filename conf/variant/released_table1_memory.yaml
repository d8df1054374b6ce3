# @package _global_
# The released code's settings with one difference to Table 1 taken back: Table 1's memory (250, learning from 50, with replacement) instead of 100 from 21.
defaults:
  - released_code
  - _self_

tag: released_table1_memory
agent:
  memory_size: 250
  replay_start: 50
  replacement: true
