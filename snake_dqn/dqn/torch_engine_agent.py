"""The learner on the torch engine (agent.engine=torch): DQNAgent's acting, replay and exploration,
with Q, Q-hat, the loss and the optimizer in PyTorch (snake_dqn/dqn/torch_engine.py)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch

from .agent import DQNAgent
from .replay import DeviceReplayMemory
from .torch_engine import build_q, td_loss


class Batch(NamedTuple):
    """A minibatch as torch tensors (K, B, ...): views of the sampled numpy arrays."""

    obs: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_obs: torch.Tensor
    discounts: torch.Tensor
    next_masks: torch.Tensor | None


class TorchDQNAgent(DQNAgent):
    engine = "torch"

    def _memory(self, agent, obs_dim: int, n_actions: int | None):
        device = getattr(agent, "device", "cpu")
        if device == "cpu":  # the minibatches are torch views of the numpy memory's samples
            return super()._memory(agent, obs_dim, n_actions)
        return DeviceReplayMemory(agent.memory_size, obs_dim, self.seeds, n_actions, device)

    def _build(self, agent, obs_dim: int, action_values, scale) -> None:
        device = getattr(agent, "device", "cpu")
        self.online = build_q(agent, obs_dim, action_values, self.seeds, scale, device)
        self.target = build_q(agent, obs_dim, action_values, self.seeds, scale, device)
        self.q, self.q_target = self.online.module, self.target.module
        self.q_target.load_state_dict(self.q.state_dict())  # theta- = theta
        for p in self.q_target.parameters():
            p.requires_grad_(False)
        params = list(self.q.parameters())
        if agent.optimizer == "adam":
            self.optimizer = torch.optim.Adam(params, lr=agent.lr, eps=agent.adam_eps, foreach=True)
        else:  # Keras' RMSprop: rho 0.9, eps 1e-7 by default (AgentConfig)
            self.optimizer = torch.optim.RMSprop(
                params, lr=agent.lr, alpha=agent.rmsprop_alpha, eps=agent.rmsprop_eps, foreach=True
            )
        final, total = agent.lr_final_fraction, self._total_updates
        self.scheduler = torch.optim.lr_scheduler.LambdaLR(
            self.optimizer, lambda update: 1.0 - (1.0 - final) * min(1.0, update / total)
        )

    def _batch(self) -> Batch:
        if isinstance(self.memory, DeviceReplayMemory):  # gathered on the device: indices go across
            m = self.memory.sample_on_device(self.cfg.minibatch_size, self.cfg.replacement)
            fields = ("observations", "actions", "rewards", "next_observations", "discounts")
            return Batch(*(m[f] for f in fields), m.get("next_masks"))
        t = self.memory.sample(self.cfg.minibatch_size, self.cfg.replacement)
        masks = torch.from_numpy(t.next_masks) if t.next_masks is not None else None
        return Batch(*(torch.from_numpy(np.ascontiguousarray(x)) for x in t[:5]), masks)

    def td_target(self, b: Batch) -> torch.Tensor:
        """y_j = r_j + discount_j max_a' Q-hat(s_j+1, a') (discount gamma, or gamma^n for n-step), or
        with double: Q-hat at argmax_a' Q(s_j+1, a'); a' over the allowed actions when masking."""
        if self.cfg.double:
            online_q = self.online.all_q(b.next_obs)
            if b.next_masks is not None:
                online_q = online_q.masked_fill(~b.next_masks, -torch.inf)
            chosen = online_q.argmax(dim=-1)
            next_value = self.target.q_taken(b.next_obs, chosen)
            if b.next_masks is not None:
                allowed = b.next_masks.gather(-1, chosen[..., None])[..., 0]
                next_value = next_value.masked_fill(~allowed, -torch.inf)
        else:
            next_q = self.target.all_q(b.next_obs)
            if b.next_masks is not None:
                next_q = next_q.masked_fill(~b.next_masks, -torch.inf)
            next_value = next_q.max(dim=-1).values
        return b.rewards + b.discounts * next_value

    def _step(self, loss: torch.Tensor) -> None:
        self.optimizer.zero_grad()
        loss.backward()
        self.optimizer.step()

    def _update(self) -> tuple[np.ndarray, np.ndarray]:
        for _ in range(self.cfg.updates_per_iteration):
            b = self._batch()
            with torch.no_grad():
                target = self.td_target(b)
            if self.cfg.update == "per_sample":  # the released code: one step per transition
                for j in range(target.shape[1]):
                    q_j = self.online.q_taken(b.obs[:, j : j + 1], b.actions[:, j : j + 1])
                    self._step(td_loss(q_j, target[:, j : j + 1], self.cfg.loss))
                with torch.no_grad():
                    q_values = self.online.q_taken(b.obs, b.actions)
            else:
                q_values = self.online.q_taken(b.obs, b.actions)
                self._step(td_loss(q_values, target, self.cfg.loss))
            if self.cfg.lr_final_fraction != 1.0:
                self.scheduler.step()
            self.updates += 1
        # The one crossing to the CPU besides the actions: the harness's divergence check and logging.
        q = q_values.detach().cpu().numpy()
        return target.cpu().numpy() - q, q

    def learning_rate(self) -> float:
        return float(self.optimizer.param_groups[0]["lr"])

    def update_target(self) -> None:
        """Q-hat = Q (target_tau = 1), or the soft update Q-hat <- tau Q + (1 - tau) Q-hat."""
        tau = self.cfg.target_tau
        with torch.no_grad():
            for p_target, p in zip(self.q_target.parameters(), self.q.parameters()):
                if tau == 1.0:
                    p_target.copy_(p)
                else:
                    p_target.mul_(1.0 - tau)
                    p_target.add_(tau * p)

    def state_dict(self) -> dict:
        """The checkpoint's state on the CPU (it loads on a machine without the training's GPU)."""
        state = {**super().state_dict(), "scheduler": self.scheduler.state_dict()}
        return _on_cpu(state)

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.scheduler.load_state_dict(state["scheduler"])


def _on_cpu(value):
    """Every tensor of a nested state (dicts, lists, tuples) copied to the CPU."""
    if isinstance(value, torch.Tensor):
        return value.cpu()
    if isinstance(value, dict):
        return {k: _on_cpu(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_on_cpu(v) for v in value)
    return value
