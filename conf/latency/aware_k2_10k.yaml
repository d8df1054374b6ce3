# @package _global_
# Latency of 2 action(s), delay-aware (aware_k2) trained twice as long: 10,000 iterations
# (agent.episodes 20) with a memory of the whole run (10,000 transitions). The observation is 2k inputs
# larger and the reward of an action arrives k steps after the choice; on seeds 0-31 the longer run
# raises the share of seeds at 0.9 over all tasks at k = 2 (0.56 -> 0.69; k = 1 0.73 -> 0.74) and
# lowers it on the swimmer's turns (docs/results/latency_choice/). Its own row of +experiment=latency.
task:
  latency: 2
  latency_aware: true
agent:
  episodes: 20
  memory_size: 10000

tag: aware_k2_10k
