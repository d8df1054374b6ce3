"""QR-DQN (Dabney, Rowland, Bellemare, Munos, AAAI 2018; sb3-contrib's `QRDQN`) on the torch engine:
N quantiles of the return per action instead of its mean, trained with the quantile Huber loss.

It changes the network's output and the loss, and nothing else of the learner:

- the network maps a state to (n_actions, N) quantiles (the paper's ReLU MLP of agent.hidden, one
  per seed); Q(s, a) is their mean, so acting, the greedy policy, evaluation and the yardstick's
  |Q - Q*| read it like any Q;
- the target is the N quantiles of Q-hat at s' for a* = argmax_a' of their mean (with agent.double,
  the online network's argmax), r + discount * theta_j(s', a*);
- the loss is sum_i mean_j |tau_i - 1{u_ij < 0}| Huber_kappa(u_ij) / kappa with u_ij = target_j -
  theta_i(s, a) and tau_i = (2i + 1) / 2N, each seed's minibatch mean, summed over the seeds.

Use: `+variant=qr_dqn` (conf/variant/qr_dqn.yaml), or
`+agent.learner={_target_: snake_dqn.algorithms.qr_dqn.QRDQNLearner, n_quantiles: 25}`.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from ..dqn.torch_engine import Batch, SeedStack, TorchLearner, TorchQ


class QuantileQ(TorchQ):
    """TorchQ of a network with (n_actions, N) quantile outputs per state: Q is their mean."""

    def __init__(self, module, action_values, n_state, n_quantiles, input_scale=None, device="cpu"):
        super().__init__(module, action_values, n_state, input_scale, per_action=True, device=device)
        self.n_quantiles = int(n_quantiles)

    def quantiles(self, obs: torch.Tensor) -> torch.Tensor:
        """(K, B, n_state) -> (K, B, n_actions, N)."""
        x = obs * self._scale[: self.n_state] if self._scale is not None else obs
        out = self.module(x)
        return out.reshape(*out.shape[:-1], len(self.action_values), self.n_quantiles)

    def _run(self, x: torch.Tensor) -> torch.Tensor:  # Q(s, .) of every action: the quantiles' mean
        return self.quantiles(x).mean(dim=-1)

    def quantiles_taken(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """(K, B, N) the quantiles of the actions (K, B)."""
        q = self.quantiles(obs)
        index = actions[..., None, None].expand(*actions.shape, 1, self.n_quantiles)
        return q.gather(-2, index)[..., 0, :]


def quantile_mlp(n_state: int, n_outputs: int, hidden) -> nn.Module:
    """The paper's ReLU MLP on the state alone, n_outputs values."""
    sizes, layers = [n_state, *hidden], []
    for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(fan_in, fan_out), nn.ReLU()]
    return nn.Sequential(*layers, nn.Linear(sizes[-1], n_outputs))


def quantile_huber_loss(prediction: torch.Tensor, target: torch.Tensor, kappa: float = 1.0) -> torch.Tensor:
    """prediction, target (K, B, N): the quantile Huber loss, each seed's minibatch mean, summed."""
    n = prediction.shape[-1]
    tau = (torch.arange(n, dtype=prediction.dtype, device=prediction.device) + 0.5) / n
    u = target[..., None, :] - prediction[..., :, None]  # (K, B, N_prediction, N_target)
    huber = F.huber_loss(prediction[..., :, None].expand_as(u), target[..., None, :].expand_as(u),
                         reduction="none", delta=kappa)  # fmt: skip
    weight = (tau[:, None] - (u.detach() < 0).to(u.dtype)).abs()
    per_sample = (weight * huber / kappa).mean(dim=-1).sum(dim=-1)  # mean over targets, sum over quantiles
    return per_sample.mean(dim=1).sum()


class QRDQNLearner(TorchLearner):
    """The torch engine's learner with a quantile head and the quantile Huber loss.

    Args:
        agent, n_state, action_values, seeds, input_scale: as TorchLearner's.
        n_quantiles: N, the quantiles per action.
        kappa: the Huber loss's threshold.
    """

    engine = "qr_dqn"

    def __init__(self, agent, n_state, action_values, seeds, input_scale=None, n_quantiles=25, kappa=1.0):
        self.n_quantiles, self.kappa = int(n_quantiles), float(kappa)
        if self.n_quantiles < 1:
            raise ValueError(f"agent.learner.n_quantiles={n_quantiles!r} is invalid: must be >= 1")
        if not self.kappa > 0:
            raise ValueError(f"agent.learner.kappa={kappa!r} is invalid: must be > 0")
        if getattr(agent, "network", None):  # its head is its own: the paper's MLP on the state
            raise ValueError(
                "agent.network is invalid with QR-DQN: its quantile head is built on the paper's MLP"
            )
        super().__init__(agent, n_state, action_values, seeds, input_scale)

    def build_q(self, agent, n_state, action_values, seeds, input_scale) -> QuantileQ:
        n_outputs = len(action_values) * self.n_quantiles
        modules = []
        for seed in seeds:  # each seed's network under its own generator, as the torch engine's
            with torch.random.fork_rng(devices=[]):
                torch.manual_seed(int(seed))
                modules.append(quantile_mlp(n_state, n_outputs, tuple(agent.hidden)))
        stack = SeedStack(modules)
        return QuantileQ(stack, action_values, n_state, self.n_quantiles, input_scale, self.device)

    def td_target(self, b: Batch) -> torch.Tensor:
        """(K, B, N): r + discount * the quantiles of Q-hat at s' for the greedy a*."""
        next_quantiles = self.target.quantiles(b.next_obs)
        chooser = self.online.all_q(b.next_obs) if self.cfg.double else next_quantiles.mean(dim=-1)
        if b.next_masks is not None:
            chooser = chooser.masked_fill(~b.next_masks, -torch.inf)
        chosen = chooser.argmax(dim=-1)
        index = chosen[..., None, None].expand(*chosen.shape, 1, self.n_quantiles)
        best = next_quantiles.gather(-2, index)[..., 0, :]
        return b.rewards[..., None] + b.discounts[..., None] * best

    def q_taken(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        return self.online.quantiles_taken(obs, actions)

    def loss(self, prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        return quantile_huber_loss(prediction, target, self.kappa)

    def expected(self, values: torch.Tensor) -> torch.Tensor:
        return values.mean(dim=-1)
