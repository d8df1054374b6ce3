"""snake_dqn: deep Q-learning of snake-robot gaits on geometric-mechanics models.

Importing the package registers the Gymnasium environments `snake_dqn/WheeledSnake-v0` and
`snake_dqn/Swimmer-v0`.
"""

from . import envs  # noqa: F401  (registers the environments)


def load_policy(run_dir, seed=None):
    """The greedy policy argmax_a Q(s, a) of one seed of a saved training run.

    Args:
        run_dir: the run's folder (it holds checkpoint.pt), e.g. "outputs/my-run".
        seed: which of the run's seeds (a run of several keeps one network per seed); its first
            when None.

    Returns:
        A callable `Policy`: `policy(obs)` takes one observation, `(alpha_1, ..., alpha_n, theta)`
        as the env gives it (`policy.n_obs` numbers; more for a delay-aware run), and returns the
        action's index, an int; a batch `(B, n_obs)` gives B of them. `policy.q_values(batch)` is Q
        of every action, `policy.env_kwargs` the env's settings it was trained with,
        `policy.observation_space` the box it was trained on (outside it, a warning; None for a
        delay-aware, goal-conditioned or perturbed run).

    Raises:
        snake_dqn.common.errors.UsageError: `run_dir` holds no readable checkpoint, `seed` is not
            one of the run's seeds, or the run's own network (`agent.network`) cannot be built.
        ValueError (from the policy): an observation of the wrong shape, or NaN or infinity.
    """
    from .run.checkpoint import load_policy as _load

    return _load(run_dir, seed)


__version__ = "0.1.0"
