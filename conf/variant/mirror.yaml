# @package _global_
# Table 1 with one change: each transition stored with its mirror image (the swimmer only).
tag: mirror
agent:
  symmetry: [mirror]
