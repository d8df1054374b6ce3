"""The fast engine (agent.engine=fast): the paper's state-action MLP (QNetwork) trained through
compiled kernels (snake_dqn.dqn.kernels) on numpy views of its parameters, with RMSprop and Adam as
one compiled pass each. `FastLearner` is this engine behind snake_dqn.dqn.learner.Learner; the torch
engine (torch_engine.py) is the reference it is checked against. `q_function` is what the loop, the
harness and the evaluation call any engine's Q through."""

from __future__ import annotations

import math

import numpy as np
import torch

from .network import QNetwork

_kernels = None


def _compiled():
    """snake_dqn.dqn.kernels, imported at the first call: numba (and its 110 MB of LLVM) only where
    the fast engine runs; the module kept here, so a call costs no import machinery afterwards."""
    global _kernels
    if _kernels is None:
        from . import kernels

        _kernels = kernels
    return _kernels


class FastQ:
    """The training hot path's view of a QNetwork: numpy arrays sharing the parameters' memory, with a
    hand-written forward and backward pass.

    The network is tiny (5 -> 50 -> 10 -> 1), so the cost of a step is the per-call overhead of the
    array library and, for the all-actions evaluation of a 32-seed minibatch, numpy's elementwise
    passes: every layer writes into a buffer kept per input shape, and large elementwise passes run
    through torch's kernels on the same memory. Updating the numpy views updates the torch
    parameters in place, so checkpoints, evaluation and the autograd forward pass
    (`QNetwork.forward`, which tests compare this with) always see the same weights.
    """

    #: layers wider than this run their matmuls through torch (3x faster than numpy's batched
    #: matmul there, e.g. the released code's 15,050 units); below it numpy's lower call overhead wins
    WIDE = 1024
    #: elementwise passes over at least this many numbers run through torch's kernels
    TORCH_ELEMENTWISE = 4096
    #: hidden units per block when a wide one-hidden-layer network evaluates many rows without a
    #: backward pass (targets, greedy actions): the blocks' activations stay in cache
    BLOCK = 1024

    def __init__(self, network: QNetwork):
        self.flat = network.flat.numpy()
        self.weights = [w.detach().numpy() for w in network.weights]
        self.biases = [b.detach().numpy() for b in network.biases]
        self.action_values = network.action_values.numpy()
        self.input_scale = network.input_scale.numpy()
        self._scaled = not np.all(self.input_scale == 1)
        self.grad = np.zeros_like(self.flat)
        self._grad_weights, self._grad_biases = self.split(self.grad)[0::2], self.split(self.grad)[1::2]
        self._buffers: dict[tuple, list | np.ndarray] = {}  # layer outputs per shape; all-actions inputs
        self._wide = max(w.shape[2] for w in self.weights) > self.WIDE
        # torch views of the same memory
        self._weights_t = [torch.from_numpy(w) for w in self.weights]
        self._biases_t = [torch.from_numpy(b) for b in self.biases]
        if self._wide:
            self._grad_weights_t = [torch.from_numpy(g) for g in self._grad_weights]
            self._grad_biases_t = [torch.from_numpy(g) for g in self._grad_biases]
        #: the compiled kernels (snake_dqn.dqn.kernels) serve every network but the wide one
        self.fused = not self._wide
        d = self.n_state
        self.kernel_args = (tuple(self.weights), tuple(self.biases))
        self.grad_args = (tuple(self._grad_weights), tuple(self._grad_biases))
        self.state_scale = np.ascontiguousarray(self.input_scale[:d], dtype=np.float32)
        scaled_actions = self.action_values * self.input_scale[d:]
        self.actions_scaled = np.ascontiguousarray(scaled_actions, dtype=np.float32)

    @property
    def n_seeds(self) -> int:
        return self.weights[0].shape[0]

    @property
    def n_inputs(self) -> int:
        """State plus action inputs."""
        return self.weights[0].shape[1]

    @property
    def n_state(self) -> int:
        return self.n_inputs - self.action_values.shape[1]

    @property
    def wide(self) -> bool:
        """A layer wider than 1,024 units (the released code's network)."""
        return max(w.shape[2] for w in self.weights) > 1024

    @property
    def expensive(self) -> bool:
        """snake_dqn.common.interfaces.QFunction's flag: a wide layer is costly to sweep."""
        return self.wide

    def split(self, flat: np.ndarray) -> list[np.ndarray]:
        """Views of a flat array (laid out like `flat`) shaped as weight 0, bias 0, weight 1, ..."""
        views, offset = [], 0
        for w, b in zip(self.weights, self.biases):
            for p in (w, b):
                views.append(flat[offset : offset + p.size].reshape(p.shape))
                offset += p.size
        return views

    def _layer_buffers(self, k: int, n: int, dtype) -> list[tuple[np.ndarray, torch.Tensor]]:
        """One output array per layer for K x N rows (with a torch view of the same memory), made
        once per shape and reused."""
        key = (k, n, np.dtype(dtype))
        if key not in self._buffers:
            arrays = [np.empty((k, n, w.shape[2]), dtype=dtype) for w in self.weights]
            self._buffers[key] = [(a, torch.from_numpy(a)) for a in arrays]
        return self._buffers[key]

    def forward(self, x: np.ndarray, keep: bool = True) -> tuple[np.ndarray, list[np.ndarray]]:
        """(K, N, n_in) -> Q (K, N), and each layer's input (for the backward pass; valid until the
        next forward pass of the same shape, since the layers' outputs live in reused buffers).
        With keep=False nothing is kept for a backward pass (a wide network then works in blocks)."""
        if self._wide:
            if not keep and len(self.weights) == 2:
                return self._values_blocked(x), []
            return self._forward_torch(x)
        inputs = []
        last = len(self.weights) - 1
        buffers = self._layer_buffers(x.shape[0], x.shape[1], np.result_type(x, self.weights[0]))
        # numpy's matmul is the faster for these shapes; for the elementwise passes torch's in-place
        # kernels are (3-5x) on large arrays and numpy's lower call overhead on small ones. Both are
        # exactly rounded, so the result does not depend on the choice.
        for i, (w, b, (out, out_t)) in enumerate(zip(self.weights, self._biases_t, buffers)):
            inputs.append(x)
            np.matmul(x, w, out=out)
            if out.size >= self.TORCH_ELEMENTWISE:
                out_t.add_(b)
                if i < last:
                    out_t.relu_()
            else:
                np.add(out, self.biases[i], out=out)
                if i < last:
                    np.maximum(out, 0.0, out=out)
            x = out
        return x[..., 0].copy(), inputs

    def backward(self, inputs: list[np.ndarray], d_q: np.ndarray) -> np.ndarray:
        """The gradient of sum(d_q * Q) with respect to every weight and bias, written into and
        returned as the flat array `grad` (laid out like `flat`; `split` gives each parameter's)."""
        if self._wide:
            return self._backward_torch(inputs, d_q)
        d = d_q[..., None]
        for i in range(len(self.weights) - 1, -1, -1):
            x = inputs[i]
            np.sum(d, axis=1, keepdims=True, out=self._grad_biases[i])
            np.matmul(np.swapaxes(x, 1, 2), d, out=self._grad_weights[i])
            if i > 0:
                d = (d @ np.swapaxes(self.weights[i], 1, 2)) * (x > 0)  # x = relu(previous) here
        return self.grad

    def _forward_torch(self, x: np.ndarray):
        inputs, last = [], len(self.weights) - 1
        h = torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32))
        for i, (w, b) in enumerate(zip(self._weights_t, self._biases_t)):
            inputs.append(h)
            h = torch.baddbmm(b, h, w)
            if i < last:
                h = torch.relu_(h)
        return h[..., 0].numpy(), inputs

    def _values_blocked(self, x: np.ndarray) -> np.ndarray:
        """Q of a one-hidden-layer wide network, the hidden layer taken BLOCK units at a time:
        Q = b2 + sum over blocks of relu(x W1[:, block] + b1[block]) W2[block]."""
        (w1, w2), (b1, b2) = self._weights_t, self._biases_t
        h_in = torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32))
        k, n, width = h_in.shape[0], h_in.shape[1], w1.shape[2]
        q = b2.expand(k, n, 1).clone()
        hidden = torch.empty(k, n, min(self.BLOCK, width))
        for start in range(0, width, self.BLOCK):
            stop = min(start + self.BLOCK, width)
            h = hidden[:, :, : stop - start]
            torch.baddbmm(b1[:, :, start:stop], h_in, w1[:, :, start:stop], out=h)
            torch.relu_(h)
            q.baddbmm_(h, w2[:, start:stop])
        return q[..., 0].numpy()

    def _backward_torch(self, inputs, d_q: np.ndarray) -> np.ndarray:
        d = torch.from_numpy(np.ascontiguousarray(d_q, dtype=np.float32))[..., None]
        for i in range(len(self.weights) - 1, -1, -1):
            x = inputs[i]
            torch.sum(d, dim=1, keepdim=True, out=self._grad_biases_t[i])
            torch.bmm(x.transpose(1, 2), d, out=self._grad_weights_t[i])
            if i > 0:
                d = torch.bmm(d, self._weights_t[i].transpose(1, 2)) * (x > 0)
        return self.grad

    def state_action(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The network's input for (obs, action index) pairs, scaled as `QNetwork.forward` scales it."""
        x = np.concatenate([obs, self.action_values[actions]], axis=-1)
        return x * self.input_scale if self._scaled else x

    def all_q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q(s, a) of every action, obs (K, B, n_obs) -> (K, B, n_actions), in one forward pass
        (one kernel call: the first layer's state part once per state, each action's part added)."""
        k, b, d = obs.shape
        if (k, d) != (self.n_seeds, self.n_state):  # the kernel reads exactly these: nothing else
            raise ValueError(
                f"obs of shape {obs.shape} is invalid: expected ({self.n_seeds}, batch, {self.n_state})"
            )
        n = len(self.action_values)
        if self.fused:
            kernels = _compiled()  # numba (and its 110 MB of LLVM) only for the fast engine

            out = np.empty((k, b, n), dtype=np.float32)
            obs = np.ascontiguousarray(obs, dtype=np.float32)
            kernels.all_q_values(*self.kernel_args, obs, self.state_scale, self.actions_scaled, out)
            return out
        key = ("pairs", k, b, d)
        if key not in self._buffers:  # the action columns never change: filled (and scaled) once
            pairs = np.empty((k, b, n, d + self.action_values.shape[1]), dtype=np.float32)
            pairs[..., d:] = self.action_values
            if self._scaled:
                pairs[..., d:] *= self.input_scale[d:]
            self._buffers[key] = pairs
        pairs = self._buffers[key]
        # scaled once per state, then copied to its n rows (2.5x faster than scaling the n copies)
        pairs[..., :d] = (obs * self.input_scale[:d] if self._scaled else obs)[:, :, None, :]
        q, _ = self.forward(pairs.reshape(k, b * n, -1), keep=False)
        return q.reshape(k, b, n)

    def greedy(self, obs: np.ndarray, allowed: np.ndarray | None = None) -> np.ndarray:
        """argmax_a Q(s, a) per seed for obs (K, obs_dim); with `allowed` over those actions only."""
        q = self.all_q_values(np.asarray(obs, dtype=np.float32)[:, None, :])[:, 0]
        return (q if allowed is None else np.where(allowed, q, -np.inf)).argmax(axis=-1)

    def copy_from(self, other: FastQ, tau: float = 1.0) -> None:
        """theta- <- theta (tau = 1), or the soft (Polyak) update theta- <- tau theta + (1 - tau) theta-."""
        if tau == 1.0:
            np.copyto(self.flat, other.flat)
        else:
            self.flat *= 1.0 - tau
            self.flat += tau * other.flat


def greedy_actions(
    network: QNetwork | FastQ, obs: np.ndarray, allowed: np.ndarray | None = None
) -> np.ndarray:
    """argmax_a Q(s, a) per seed for obs (K, obs_dim), one batched network evaluation: the one
    greedy-action function of training (epsilon-greedy) and evaluation. With `allowed` (K, n_actions)
    the argmax runs over the allowed actions only."""
    return q_function(network).greedy(obs, allowed)


def q_function(network):
    """What the loop, the harness and the evaluation call Q through: a QNetwork's FastQ, or a Q
    function as it is (FastQ, the torch engine's TorchQ: all_q_values, greedy, n_seeds, n_state)."""
    return FastQ(network) if isinstance(network, QNetwork) else network


class FastLearner:
    """The fast engine behind snake_dqn.dqn.learner.Learner: Q and Q-hat as QNetworks read and written
    through numpy views (FastQ), every update one compiled call (snake_dqn.dqn.kernels: the TD
    target and the loss are written there, once), the optimizer one compiled pass.

    Args:
        agent: the AgentConfig (hidden, init, optimizer and its settings, double, loss, update).
        n_state: the observation's length.
        action_values: (n_actions, n_joints) the actions' joint velocities.
        seeds: one learner per seed, seed k initialised with seeds[k].
        input_scale: (n_state + n_joints,) factors of the network's inputs, or None.
    """

    engine = "fast"

    def __init__(self, agent, n_state: int, action_values, seeds: list[int], input_scale=None):
        self.cfg = agent
        args = (n_state, torch.as_tensor(action_values), tuple(agent.hidden), list(seeds), input_scale)
        self.network = QNetwork(*args, init=agent.init)
        self.target_network = QNetwork(*args, init=agent.init)
        self.target_network.load_state_dict(self.network.state_dict())
        # The updates work on numpy views of both networks' parameters: same weights, less overhead.
        self.q, self.target = FastQ(self.network), FastQ(self.target_network)
        if agent.optimizer == "adam":
            self.optimizer = Adam(self.q.flat, lr=agent.lr, eps=agent.adam_eps)
        else:
            self.optimizer = RMSprop(
                self.q.flat, lr=agent.lr, alpha=agent.rmsprop_alpha, eps=agent.rmsprop_eps
            )

    _no_masks = np.ones((1, 1, 1), dtype=bool)

    def _memory_args(self, memory) -> tuple:
        masks = memory.next_masks if memory.next_masks is not None else self._no_masks
        return (memory.observations, memory.actions, memory.rewards, memory.next_observations,
                memory.discounts, masks, memory.next_masks is not None)  # fmt: skip

    def targets(self, memory, index: np.ndarray) -> np.ndarray:
        """(K, B) the TD targets of the minibatch `index` (K, B) of `memory` (kernels.td_targets)."""
        kernels = _compiled()  # numba only where the fast engine runs

        q, target = self.q, self.target
        y = np.empty(index.shape, np.float32)
        kernels.td_targets(
            *q.kernel_args, *target.kernel_args, *self._memory_args(memory), index, q.state_scale,
            q.actions_scaled, self.cfg.double, y,
        )  # fmt: skip
        return y

    def update(self, memory, index: np.ndarray, lr: float) -> tuple[np.ndarray, np.ndarray]:
        """One update on the minibatch `index` (K, B) of `memory` at learning rate lr: one gradient
        step on its mean loss, or (agent.update=per_sample, the released code) one step per
        transition towards the targets of Q-hat before the first. Returns (y - Q, Q), (K, B) each,
        with Q before the step (minibatch) or after the last (per_sample)."""
        kernels = _compiled()

        cfg, q, target = self.cfg, self.q, self.target
        self.optimizer.lr = lr
        k, b = index.shape
        td_error, q_values = np.empty((k, b), np.float32), np.empty((k, b), np.float32)
        huber = cfg.loss == "huber"
        if cfg.update != "per_sample":
            kernels.minibatch_update(
                *q.kernel_args, *target.kernel_args, *q.grad_args, *self._memory_args(memory), index,
                q.state_scale, q.actions_scaled, cfg.double, huber, td_error, q_values,
            )  # fmt: skip
            self.optimizer.step(q.grad)
            return td_error, q_values
        y = self.targets(memory, index)
        observations, actions = memory.observations, memory.actions
        # contiguous (K, 1) columns: the kernel's argument types are the same for every K (numba
        # compiles one kernel per layout, and a column of a (1, B) array is contiguous, of (K, B) not)
        td_column, q_column = np.empty((k, 1), np.float32), np.empty((k, 1), np.float32)
        for j in range(b):  # the released code: one step per transition
            column = np.ascontiguousarray(index[:, j : j + 1])
            kernels.target_update(
                *q.kernel_args, *q.grad_args, observations, actions, column, q.state_scale,
                q.actions_scaled, np.ascontiguousarray(y[:, j : j + 1]), huber, td_column, q_column,
            )  # fmt: skip
            td_error[:, j], q_values[:, j] = td_column[:, 0], q_column[:, 0]
            self.optimizer.step(q.grad)
        kernels.q_taken(
            *q.kernel_args, observations, actions, index, q.state_scale, q.actions_scaled, q_values
        )
        return y - q_values, q_values

    def sync_target(self, tau: float = 1.0) -> None:
        """Q-hat = Q (tau = 1), or the soft update Q-hat <- tau Q + (1 - tau) Q-hat."""
        self.target.copy_from(self.q, tau)

    def state_dict(self) -> dict:
        return {
            "q": self.network.state_dict(),
            "q_target": self.target_network.state_dict(),
            "optimizer": self.optimizer.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.network.load_state_dict(state["q"])
        self.target_network.load_state_dict(state["q_target"])
        self.optimizer.load_state_dict(state["optimizer"])


class RMSprop:
    """RMSprop exactly as torch.optim.RMSprop without momentum or centering, on a flat numpy array of
    parameters: v <- alpha v + (1 - alpha) g^2;  p <- p - lr g / (sqrt(v) + eps). Elementwise, so one
    optimizer over seed-stacked parameters is K independent optimizers; one compiled pass
    (kernels.rmsprop_step)."""

    def __init__(self, parameters: np.ndarray, lr: float, alpha: float, eps: float):
        self.parameters, self.lr, self.alpha, self.eps = parameters, lr, alpha, eps
        self.square_avg = np.zeros_like(parameters)

    def step(self, grad: np.ndarray) -> None:
        kernels = _compiled()

        kernels.rmsprop_step(self.parameters, grad, self.square_avg, self.lr, self.alpha, self.eps)

    def state_dict(self) -> dict:
        return {"square_avg": torch.from_numpy(self.square_avg.copy())}

    def load_state_dict(self, state: dict) -> None:
        np.copyto(self.square_avg, state["square_avg"].numpy())


class Adam:
    """Adam exactly as torch.optim.Adam (no weight decay, no amsgrad) on a flat numpy array:
    m <- b1 m + (1 - b1) g;  v <- b2 v + (1 - b2) g^2;
    p <- p - lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps), as torch computes it; one
    compiled pass (kernels.adam_step)."""

    def __init__(self, parameters: np.ndarray, lr: float, betas=(0.9, 0.999), eps: float = 1e-8):
        self.parameters, self.lr, self.eps = parameters, lr, eps
        self.beta1, self.beta2 = betas
        self.exp_avg = np.zeros_like(parameters)
        self.exp_avg_sq = np.zeros_like(parameters)
        self.steps = 0

    def step(self, grad: np.ndarray) -> None:
        self.steps += 1
        step_size = self.lr / (1.0 - self.beta1**self.steps)
        bias2_sqrt = math.sqrt(1.0 - self.beta2**self.steps)
        kernels = _compiled()

        kernels.adam_step(
            self.parameters,
            grad,
            self.exp_avg,
            self.exp_avg_sq,
            step_size,
            bias2_sqrt,
            self.beta1,
            self.beta2,
            self.eps,
        )

    def state_dict(self) -> dict:
        return {
            "exp_avg": torch.from_numpy(self.exp_avg.copy()),
            "exp_avg_sq": torch.from_numpy(self.exp_avg_sq.copy()),
            "steps": self.steps,
        }

    def load_state_dict(self, state: dict) -> None:
        np.copyto(self.exp_avg, state["exp_avg"].numpy())
        np.copyto(self.exp_avg_sq, state["exp_avg_sq"].numpy())
        self.steps = int(state["steps"])
