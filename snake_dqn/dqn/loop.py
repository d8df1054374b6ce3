"""Algorithm 1's loop without the harness (no checkpoints, logging or evaluations): for envs whose
task has no yardstick of its own (goal-conditioned navigation, Gymnasium's Swimmer-v5).
`snake_dqn.train` is the full run with its harness."""

from __future__ import annotations


def plain_training_loop(agent, env, a, seeds: list[int], options: dict | None = None) -> None:
    """`a.episodes` x `a.iterations_per_episode` iterations of epsilon-greedy acting, storing in D,
    a gradient step once D holds replay_start transitions and Q-hat = Q every target_update."""
    for episode in range(a.episodes):
        obs, _ = env.reset(seed=seeds if episode == 0 else None, options=options)
        for i in range(a.iterations_per_episode):
            t = episode * a.iterations_per_episode + i
            epsilon = agent.epsilon(t)
            actions = agent.act(obs, epsilon)
            next_obs, rewards, _, _, info = env.step(actions)
            agent.observe(obs, actions, rewards, next_obs, info)
            obs = next_obs
            if agent.ready():
                agent.update()
            if (t + 1) % a.target_update == 0:
                agent.update_target()
        agent.end_episode()
