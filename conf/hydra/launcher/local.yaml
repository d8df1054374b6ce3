# Local parallel jobs through hydra-joblib-launcher: one job per core (n_jobs=-1), each job training
# with torch_threads=1 (the default of every run), so jobs do not fight over cores.
#   python -m snake_dqn.train -m hydra/launcher=local robot=wheeled,swimmer task=forward
defaults:
  - joblib

n_jobs: -1
backend: loky
prefer: processes
