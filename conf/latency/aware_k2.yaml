# @package _global_
# Latency of 2 action(s) (task.latency=2), delay-aware: the observation carries the 2 pending action(s)
# (the delay MDP). Its own row of a study (+experiment=latency).
task:
  latency: 2
  latency_aware: true

tag: aware_k2
