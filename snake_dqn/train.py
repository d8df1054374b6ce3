"""`python -m snake_dqn.train ARGS` (and `snake-dqn-train`): training as a Hydra app
(snake_dqn.apps.train); from Python, `train(cfg, run_dir)` (snake_dqn.run.train)."""

from .apps.train import main
from .run.train import train

__all__ = ["main", "train"]

if __name__ == "__main__":
    main()
