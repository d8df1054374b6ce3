# A SLURM cluster through hydra-submitit-launcher. Set the partition (and account, if needed) for your
# cluster on the command line:
#   python -m snake_dqn.train -m hydra/launcher=slurm hydra.launcher.partition=cpu \
#       robot=wheeled,swimmer task=forward,backward,rotate_left,rotate_right n_seeds=5
defaults:
  - submitit_slurm

partition: ???          # the SLURM partition to queue on
timeout_min: 60         # wall-clock limit per job (a default run takes well under a minute)
cpus_per_task: 1        # training is single-threaded (torch_threads=1); raise it with n_seeds > 32
mem_gb: 2               # a training run peaks far below this
nodes: 1
tasks_per_node: 1
array_parallelism: 256  # jobs of a sweep running at once
