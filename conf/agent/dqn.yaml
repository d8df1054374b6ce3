# DQN of Algorithm 1 with Table 1's hyperparameters (fields documented in snake_dqn/run/config.py).
memory_size: 250          # N_memory
episodes: 10              # M
iterations_per_episode: 500  # T
epsilon_start: 1.0        # epsilon_0
epsilon_decay: 0.99954    # tau_decay
epsilon_min: 0.1          # floor (released code; Table 1 is silent)
replay_start: 50          # C_memory
minibatch_size: 8         # N_minibatch
gamma: 0.99
target_update: 20         # C_update
a_max: 0.39269908169872414      # pi/8
a_interval: 0.39269908169872414 # pi/8
lr: 0.0002
rmsprop_alpha: 0.9        # Keras' rho, as the authors used
rmsprop_eps: 1.0e-07      # Keras' epsilon
hidden: [50, 10]
