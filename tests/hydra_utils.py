"""Composing the real Hydra configs of conf/ in tests."""

from pathlib import Path

from hydra import compose, initialize_config_dir

from snake_dqn.config import register_configs

CONF = Path(__file__).resolve().parents[1] / "conf"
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


def compose_train(overrides=()):
    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="train", overrides=list(overrides))
