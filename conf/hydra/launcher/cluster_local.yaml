# hydra-submitit-launcher's local executor: each job is its own submitit process on this machine,
# the same code path as a SLURM run without a cluster (used by the test suite).
defaults:
  - submitit_local

timeout_min: 30
cpus_per_task: 1
gpus_per_node: 0
nodes: 1
tasks_per_node: 1
