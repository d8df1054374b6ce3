# @package _global_
# Latency of 1 action(s) (task.latency=1), delay-unaware: the observation is the robot's state alone, as a
# policy that ignores its latency sees it. Its own row of a study (+experiment=latency).
task:
  latency: 1
  latency_aware: false

tag: unaware_k1
