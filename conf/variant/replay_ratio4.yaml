# @package _global_
# Table 1 with one change: four gradient steps per iteration, each on a fresh minibatch.
tag: replay_ratio4
agent:
  updates_per_iteration: 4
