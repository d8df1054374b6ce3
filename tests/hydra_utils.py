"""Composing the real Hydra configs of conf/ in tests."""

from snake_dqn.run.config import compose_train_config as compose_train  # noqa: F401

QUICK = [
    "agent.episodes=2",
    "agent.iterations_per_episode=100",
    "eval_every=50",
    "checkpoint_every=50",
    "log_every=10",
    "progress=false",
    "write_gait_figure=false",
    "task.eval_duration=40",
]
