"""Networks that are wrong on purpose, for the torch engine's bad-input tests."""

from torch import nn


def four_outputs(n_inputs: int, n_state: int, n_actions: int) -> nn.Module:
    """A state-action network must give one value per row; this gives four."""
    return nn.Linear(n_inputs, 4)
