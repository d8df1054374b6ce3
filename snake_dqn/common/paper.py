"""The paper's constants, in one place: Table 1's hyperparameters, §5.1's seconds per action and
evaluation durations, and the reward weights of Eqs. 8-10 (Shi, Dear, Kelly, IFAC 2020).

The schema's defaults (snake_dqn.run.config), the registered Gymnasium envs (snake_dqn.envs) and the
reward (snake_dqn.envs.RewardConfig) read them from here; conf/ repeats them for Hydra, and
tests/test_layout.py checks that it repeats them exactly.
"""

from __future__ import annotations

import math

#: Table 1 of the paper: the DQN hyperparameters of every experiment.
TABLE1 = {
    "memory_size": 250,  # N_memory
    "episodes": 10,  # M
    "iterations_per_episode": 500,  # T
    "epsilon_start": 1.0,  # epsilon_0
    "epsilon_decay": 0.99954,  # tau_decay
    "replay_start": 50,  # C_memory
    "minibatch_size": 8,  # N_minibatch
    "gamma": 0.99,
    "target_update": 20,  # C_update
    "lr": 0.0002,
    "a_max": math.pi / 8,  # the largest joint velocity, rad/s
    "a_interval": math.pi / 8,  # the joint velocity grid
}

#: §4.3: the Q-network's hidden ReLU layers.
HIDDEN = (50, 10)

#: §5.1: seconds per action.
T_INTERVAL = {"wheeled": 2.0, "swimmer": 4.0}

#: §5.1: seconds of an evaluation rollout, translation and rotation.
EVAL_DURATION = {"forward": 200.0, "backward": 200.0, "rotate_left": 400.0, "rotate_right": 400.0}

#: Table 1's reward weights: c1 on the task's displacement (Eqs. 8, 10), c2 on the zero-displacement
#: penalty P0, c3 on the heading term R_theta (Eq. 9).
REWARD_WEIGHTS = {"c1": 10.0, "c2": 10.0, "c3": 1.0}

#: the released code's link lengths (the paper gives none): R of the wheeled robot, the swimmer's L.
LINK_LENGTH = {"wheeled": 2.0, "swimmer": 4.0}
