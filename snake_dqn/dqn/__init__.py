"""DQN as Algorithm 1 of the paper: replay memory, Q-network, epsilon schedule."""

from .network import Adam, FastQ, QNetwork, RMSprop
from .replay import ReplayMemory, Transitions


def epsilon_at(
    iteration: int, start: float, decay: float, minimum: float, schedule: str = "exponential", length: int = 1
) -> float:
    """Exponential: epsilon_t = max(epsilon_min, epsilon_0 * tau_decay^t), one decay per iteration.
    Linear: from epsilon_0 down to epsilon_min over `length` iterations, then flat."""
    if schedule == "linear":
        return max(minimum, start + (minimum - start) * min(1.0, iteration / length))
    return max(minimum, start * decay**iteration)


from .agent import DQNAgent  # noqa: E402  (the agent builds on the parts above)

__all__ = ["Adam", "DQNAgent", "FastQ", "QNetwork", "RMSprop", "ReplayMemory", "Transitions", "epsilon_at"]
