# @package _global_
# Latency of 2 action(s) (task.latency=2), delay-unaware: the observation is the robot's state alone, as a
# policy that ignores its latency sees it. Its own row of a study (+experiment=latency).
task:
  latency: 2
  latency_aware: false

tag: unaware_k2
