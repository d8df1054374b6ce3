"""Algorithm 1's exploration schedule."""

from __future__ import annotations


def epsilon_at(
    iteration: int, start: float, decay: float, minimum: float, schedule: str = "exponential", length: int = 1
) -> float:
    """Exponential: epsilon_t = max(epsilon_min, epsilon_0 * tau_decay^t), one decay per iteration.
    Linear: from epsilon_0 down to epsilon_min over `length` iterations, then flat."""
    if schedule == "linear":
        return max(minimum, start + (minimum - start) * min(1.0, iteration / length))
    return max(minimum, start * decay**iteration)
