"""`python -m snake_dqn.train ARGS` (and `snake-dqn-train`): training as a Hydra app
(snake_dqn.apps.train); from Python, `train(cfg, run_dir)` (snake_dqn.run.train)."""

from .apps.train import main

__all__ = ["main", "train"]  # noqa: F822 (train: the module __getattr__ below)


def __getattr__(name: str):
    """`train` on first use: the command line checks its input before torch and the kernels load."""
    if name == "train":
        from .run.train import train

        return train
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    main()
