"""Algorithm 1's loop, the one the package has: `snake_dqn.train` runs it with its harness
(resume, TensorBoard, evaluations, checkpoints); the goal-conditioned task and the Swimmer-v5
experiment run it without one, on envs whose task has no yardstick of its own."""

from __future__ import annotations

import numpy as np


def algorithm1(agent, env, seeds: list[int], start_options=None, harness=None):
    """agent.cfg.episodes (M) x agent.cfg.iterations_per_episode (T) iterations of Algorithm 1 for
    K seeds in lockstep; `start_options`: the reset options of every episode, or a function of the
    episode giving them (agent.start=weakest). With a harness: it says where to start (a resume),
    sees every loss and iteration, and its `finish()` is returned; without one, None."""
    a = agent.cfg
    M, T = a.episodes, a.iterations_per_episode
    start, obs, episode_return = harness.begin() if harness else (0, None, np.zeros(len(seeds)))
    for episode in range(start // T, M):
        if episode * T >= start:  # a new episode: initialise s_1 (randomly, unless agent.start=fixed)
            options = start_options(episode) if callable(start_options) else start_options
            obs, _ = env.reset(seed=seeds if episode == 0 else None, options=options)
            episode_return = np.zeros(len(seeds))
        for i in range(max(0, start - episode * T), T):
            t = episode * T + i
            # Select a_t by epsilon-greedy; execute it; observe r_t and s_t+1; store the transition in D.
            epsilon = agent.epsilon(t)
            actions = agent.act(obs, epsilon)
            next_obs, rewards, _, _, info = env.step(actions)
            agent.observe(obs, actions, rewards, next_obs, info)
            episode_return = episode_return + rewards
            obs = next_obs
            # Sample a minibatch from D; gradient step on (y_j - Q(s_j, a_j))^2 with
            # y_j = r_j + gamma max_a' Q-hat(s_j+1, a'). No state is terminal: truncation at T bootstraps.
            if agent.ready():
                td_error, q_values = agent.update()
                if harness:
                    harness.log_losses(t + 1, td_error, q_values)
            # Every C_update steps reset Q-hat = Q.
            if (t + 1) % a.target_update == 0:
                agent.update_target()
            if i == T - 1:  # the episode's pending n-step returns are stored before any checkpoint
                agent.end_episode()
            if harness:
                harness.after_iteration(t + 1, epsilon, obs, episode_return, episode_end=i == T - 1)
    return harness.finish() if harness else None
