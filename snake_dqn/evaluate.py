"""`python -m snake_dqn.evaluate run_dir=PATH [duration=SECONDS]` (and `snake-dqn-evaluate`): a saved
run's greedy rollout (snake_dqn.apps.evaluate)."""

from .apps.evaluate import main

__all__ = ["main"]

if __name__ == "__main__":
    main()
