# @package _global_
# The authors' submitted runner (DeepRobots 6402b0b, DQN/DQN_runner.py + DQN_agent.py, as run for
# 5,000 iterations: --episodes 10), reproduced switch by switch. Facts: ../shared/REFERENCE.md §4a.
#   t_interval 8 s; C_update 50 (counted within the episode there; with T = 500 a multiple of 50 that is
#   the same as counting globally); memory total_iterations // 50 = 100, learning once it holds more than
#   100 / 5 = 20 transitions; minibatch of 8 drawn without replacement (random.sample), one
#   train_on_batch per sample; rewards 50/50/5 (the runner's forward weights: its other tasks' weights
#   and its swimmer's middle-link frame are per job, conf/released/<robot>-<task>.yaml, the jobs of
#   +experiment=released_code); every episode from the start shape with theta 0;
#   ONE hidden ReLU layer of 15,050 units ("150_50" read by int()), Keras' Glorot init; RMSprop 2e-4.
# Left as Table 1 here: epsilon decays per iteration from the first (the runner decays it per replay
# call, i.e. from iteration 21 on: epsilon reaches its floor 21 iterations later).
tag: released_code
robot:
  t_interval: 8.0
task:
  c1: 50.0
  c2: 50.0
  c3: 5.0
agent:
  target_update: 50
  memory_size: 100
  replay_start: 21
  replacement: false
  update: per_sample
  start: fixed
  hidden: [15050]
  init: glorot
