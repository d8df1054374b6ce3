"""snake_dqn: deep Q-learning of snake-robot gaits on geometric-mechanics models.

Importing the package registers the Gymnasium environments `snake_dqn/WheeledSnake-v0` and
`snake_dqn/Swimmer-v0`.
"""

from . import envs  # noqa: F401  (registers the environments)


def load_policy(run_dir, seed=None):
    """The greedy policy of a saved training run: `action = policy(obs)` (snake_dqn.run.checkpoint.Policy)."""
    from .run.checkpoint import load_policy as _load

    return _load(run_dir, seed)


__version__ = "0.1.0"
