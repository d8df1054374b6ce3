"""snake_dqn: deep Q-learning of snake-robot gaits on geometric-mechanics models.

Importing the package registers the Gymnasium environments `snake_dqn/WheeledSnake-v0` and
`snake_dqn/Swimmer-v0`.
"""

from . import envs  # noqa: F401  (registers the environments)

__version__ = "0.1.0"
