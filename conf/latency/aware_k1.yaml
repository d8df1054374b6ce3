# @package _global_
# Latency of 1 action(s) (task.latency=1), delay-aware: the observation carries the 1 pending action(s)
# (the delay MDP). Its own row of a study (+experiment=latency).
task:
  latency: 1
  latency_aware: true

tag: aware_k1
