# @package _global_
# Table 1 with one change: Adam at Table 1's learning rate 2e-4.
tag: adam
agent:
  optimizer: adam
