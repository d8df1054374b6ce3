"""DQN as Algorithm 1 of the paper: replay memory, Q-network, epsilon schedule."""

from .network import FastQ, QNetwork, RMSprop
from .replay import ReplayMemory, Transitions


def epsilon_at(iteration: int, start: float, decay: float, minimum: float) -> float:
    """epsilon_t = max(epsilon_min, epsilon_0 * tau_decay^t): one decay per iteration."""
    return max(minimum, start * decay**iteration)


__all__ = ["FastQ", "QNetwork", "RMSprop", "ReplayMemory", "Transitions", "epsilon_at"]
