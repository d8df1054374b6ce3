"""Munchausen-DQN (Vieillard, Pietquin, Geist, NeurIPS 2020) on the torch engine: the TD target gets
the scaled log-policy bonus and bootstraps from the soft (entropy-regularised) value of Q-hat.

It changes the target and nothing else of the learner. With pi = softmax(Q-hat(s, .) / tau),

    y = r + alpha * clip(tau * log pi(a | s), l0, 0)
          + discount * sum_a' pi(a' | s') (Q-hat(s', a') - tau * log pi(a' | s')),

the sum over the allowed actions at s' when masking (discount gamma; n-step returns are refused).
The soft target takes the place of the max, so agent.double does not apply to it. The paper's
settings: tau 0.03, alpha 0.9, l0 -1 (the loss: agent.loss, Huber in the paper and in
conf/variant/munchausen.yaml).

Use: `+variant=munchausen`, or `+agent.learner={_target_: snake_dqn.algorithms.munchausen.MunchausenLearner}`.
"""

from __future__ import annotations

import torch

from ..dqn.torch_engine import Batch, TorchLearner


class MunchausenLearner(TorchLearner):
    """The torch engine's learner with Munchausen's target.

    Args:
        agent, n_state, action_values, seeds, input_scale: as TorchLearner's.
        tau: the entropy temperature of the softmax policy.
        alpha: the weight of the log-policy bonus.
        clip: l0, the lower clip of tau * log pi(a | s).
    """

    engine = "munchausen"

    def __init__(
        self, agent, n_state, action_values, seeds, input_scale=None, tau=0.03, alpha=0.9, clip=-1.0
    ):
        self.tau, self.alpha, self.clip = float(tau), float(alpha), float(clip)
        if not self.tau > 0:
            raise ValueError(f"agent.learner.tau={tau!r} is invalid: must be > 0")
        if self.clip > 0:
            raise ValueError(f"agent.learner.clip={clip!r} is invalid: must be <= 0 (log pi is)")
        if getattr(agent, "n_step", 1) > 1:  # the bonus and the soft value are those of one step
            raise ValueError(f"agent.n_step={agent.n_step!r} is invalid with Munchausen-DQN: use 1")
        super().__init__(agent, n_state, action_values, seeds, input_scale)

    def td_target(self, b: Batch) -> torch.Tensor:
        tau = self.tau
        # the bonus: tau log pi(a | s) of Q-hat's softmax policy at s, clipped to [l0, 0]
        q_s = self.target.all_q(b.obs)
        log_pi_s = torch.log_softmax(q_s / tau, dim=-1).gather(-1, b.actions[..., None])[..., 0]
        bonus = self.alpha * (tau * log_pi_s).clamp(min=self.clip, max=0.0)
        # the soft value of s': sum_a' pi (Q-hat - tau log pi), over the allowed actions
        q_next = self.target.all_q(b.next_obs)
        if b.next_masks is not None:
            q_next = q_next.masked_fill(~b.next_masks, -torch.inf)
        log_pi_next = torch.log_softmax(q_next / tau, dim=-1)
        terms = log_pi_next.exp() * (q_next - tau * log_pi_next)
        if b.next_masks is not None:  # a masked action: pi = 0, no term (not 0 * inf)
            terms = terms.masked_fill(~b.next_masks, 0.0)
        return b.rewards + bonus + b.discounts * terms.sum(dim=-1)
