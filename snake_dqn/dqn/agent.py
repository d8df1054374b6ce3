"""The learner behind Algorithm 1's loop: act, observe, update, and its state for checkpoints.

`DQNAgent` holds Q and Q-hat, the optimizer, the replay memory D and the exploration generators for
K seeds in lockstep. Every variant of DQN the package studies is an option of `AgentConfig`, read here
and nowhere else; with the defaults this is Algorithm 1 with Table 1's settings:

- update: "minibatch" (one gradient step on the minibatch's mean loss, Algorithm 1) or "per_sample"
  (one step per sample, the released code's `train_on_batch` per transition);
- updates_per_iteration (replay ratio); optimizer rmsprop | adam; loss mse | huber;
- double: the Double DQN target r + gamma Q-hat(s', argmax_a Q(s', a));
- n_step returns; input scaling; replay size, start and sampling; target period and soft updates;
- reward_scale; symmetry augmentation of stored transitions (an `augmenter`: snake_dqn.envs.symmetry);
- mask_null_actions: choices and the target's max only among actions that move the joints.

Seed k of a K-seed agent is the one-seed agent with seeds[k]: each seed draws from its own generators
and no operation mixes seeds.
"""

from __future__ import annotations

import numpy as np
import torch

from .fast_engine import Adam, FastQ, RMSprop, greedy_actions
from .network import QNetwork
from .replay import ReplayMemory
from .schedule import epsilon_at


def input_scale(env, a_max: float) -> np.ndarray:
    """Factors that bring every input of Q(s, a) to [-1, 1]: the env's own factors for its
    observation (`observation_scale`: joint angles by their largest limit, theta by pi in the
    package's envs), then the joint velocities by a_max."""
    scale = getattr(env, "observation_scale", None)
    if scale is None:
        raise ValueError(
            "agent.scale_inputs=true needs an env with an observation_scale attribute "
            f"(the factors that bring its observation to [-1, 1]); {type(env).__name__} has none"
        )
    return np.concatenate([np.asarray(scale, dtype=float), np.full(env.robot.n_joints, 1.0 / a_max)])


class NStepBuffer:
    """The last n transitions of every seed; emits (s_t, a_t, sum_i gamma^i r_t+i, s_t+n, gamma^n).
    All seeds step together, so one list serves the whole batch."""

    def __init__(self, n: int, gamma: float):
        self.n, self.gamma = n, gamma
        self.pending: list[tuple] = []

    def push(self, obs, actions, rewards, next_obs) -> list[tuple]:
        self.pending.append((obs, actions, rewards, next_obs))
        if len(self.pending) < self.n:
            return []
        out = [self._emit(self.pending)]
        self.pending.pop(0)
        return out

    def flush(self) -> list[tuple]:
        """At an episode's end: every pending start with the shorter return that remains."""
        out = [self._emit(self.pending[i:]) for i in range(len(self.pending))]
        self.pending = []
        return out

    def _emit(self, chain) -> tuple:
        ret = sum(self.gamma**i * step[2] for i, step in enumerate(chain))
        return chain[0][0], chain[0][1], ret, chain[-1][3], self.gamma ** len(chain)


class DQNAgent:
    """The fast engine: Q and Q-hat as numpy views (FastQ) with hand-written gradients and
    optimizers. TorchDQNAgent (agent.engine=torch) is the same learner on autograd and torch.optim."""

    engine = "fast"

    def __init__(self, agent, env, seeds: list[int], augmenter=None):
        self.cfg = agent
        self.seeds = list(seeds)
        obs_dim = env.single_observation_space.shape[0]
        scale = input_scale(env, agent.a_max) if agent.scale_inputs else None
        self.updates = 0  # gradient steps taken (per seed)
        iterations = agent.episodes * agent.iterations_per_episode
        self._total_updates = max(1, (iterations - agent.replay_start + 1) * agent.updates_per_iteration)
        self._build(agent, obs_dim, env.action_values, scale)
        n_actions = len(env.action_values)
        self._robot, self._t_interval = env.robot, env.t_interval
        self.memory = self._memory(agent, obs_dim, n_actions if agent.mask_null_actions else None)
        self.explore_rngs = [np.random.default_rng([s, 0xE95]) for s in self.seeds]
        self.n_step = NStepBuffer(agent.n_step, agent.gamma) if agent.n_step > 1 else None
        #: the maps of agent.symmetry (snake_dqn.envs.symmetry.Augmenter, made by the run layer's
        #: build_agent): each stored transition's images are stored too
        self.augmenter = augmenter
        if agent.symmetry and augmenter is None:
            raise ValueError(f"agent.symmetry={list(agent.symmetry)} needs an augmenter (run.learner)")

    def _memory(self, agent, obs_dim: int, n_actions: int | None) -> ReplayMemory:
        return ReplayMemory(agent.memory_size, obs_dim, self.seeds, n_actions)

    def _build(self, agent, obs_dim: int, action_values, scale) -> None:
        """Q, Q-hat (= Q) and the optimizer."""
        args = (obs_dim, torch.as_tensor(action_values), tuple(agent.hidden), self.seeds, scale)
        self.q = QNetwork(*args, init=agent.init)
        self.q_target = QNetwork(*args, init=agent.init)
        self.q_target.load_state_dict(self.q.state_dict())
        # The loop works on numpy views of both networks' parameters (FastQ): same weights, less overhead.
        self.online, self.target = FastQ(self.q), FastQ(self.q_target)
        if agent.optimizer == "adam":
            self.optimizer = Adam(self.online.flat, lr=agent.lr, eps=agent.adam_eps)
        else:
            self.optimizer = RMSprop(
                self.online.flat, lr=agent.lr, alpha=agent.rmsprop_alpha, eps=agent.rmsprop_eps
            )

    # ------------------------------------------------------------------------------ acting

    def epsilon(self, t: int) -> float:
        """Epsilon of iteration t under the configured schedule (the one place it is computed)."""
        a = self.cfg
        schedule, length = a.epsilon_schedule, a.epsilon_linear_iterations
        return epsilon_at(t, a.epsilon_start, a.epsilon_decay, a.epsilon_min, schedule, length)

    def allowed(self, obs: np.ndarray) -> np.ndarray | None:
        """(..., n_actions) the actions that move the joints from obs's joint angles, or None when
        every action is allowed (mask_null_actions off)."""
        if not self.cfg.mask_null_actions:
            return None
        alpha = np.asarray(obs, dtype=float)[..., : self._robot.n_joints]
        return self._robot.moving_actions(alpha, self.online.action_values, self._t_interval)

    def act(self, obs: np.ndarray, epsilon: float) -> np.ndarray:
        """Epsilon-greedy per seed: each seed draws from its own generator, in the same order every time."""
        allowed = self.allowed(obs)
        greedy = greedy_actions(self.online, obs, allowed)
        n = len(self.online.action_values)
        explore = np.array([rng.random() < epsilon for rng in self.explore_rngs])
        if allowed is None:
            random = [rng.integers(n) if e else -1 for rng, e in zip(self.explore_rngs, explore)]
        else:  # uniform over the allowed actions
            choices = [np.flatnonzero(row) for row in allowed]
            random = [
                c[rng.integers(len(c))] if e else -1 for rng, e, c in zip(self.explore_rngs, explore, choices)
            ]
        return np.where(explore, np.array(random), greedy)

    # --------------------------------------------------------------------------- observing

    def observe(self, obs, actions, rewards, next_obs, info) -> None:
        """Store the iteration's transition in D (as an n-step return when n_step > 1), and its images
        under the configured symmetries."""
        rewards = rewards * self.cfg.reward_scale if self.cfg.reward_scale != 1.0 else rewards
        if self.n_step is None:
            self._store(obs, actions, rewards, next_obs, self.cfg.gamma)
        else:
            for transition in self.n_step.push(obs, actions, rewards, next_obs):
                self._store(*transition)
        if self.augmenter is not None:
            for o, a, r, o2, mask in self.augmenter.images(obs, actions, next_obs, info):
                self._store(o, a, r, o2, self.cfg.gamma, mask=mask)

    def _store(self, obs, actions, rewards, next_obs, discounts, mask=None) -> None:
        self.memory.add(
            obs, actions, rewards, next_obs, discounts, mask=mask, next_masks=self.allowed(next_obs)
        )

    def end_episode(self) -> None:
        if self.n_step is not None:
            for transition in self.n_step.flush():
                self._store(*transition)

    # ---------------------------------------------------------------------------- learning

    def ready(self) -> bool:
        return len(self.memory) >= self.cfg.replay_start

    def targets(self, batch) -> np.ndarray:
        """y_j = r_j + discount_j max_a' Q-hat(s_j+1, a'), or with double: Q-hat at argmax_a' Q(s_j+1, a');
        a' over the allowed actions at s_j+1 when masking."""
        if self.cfg.double:
            online_q = self.online.all_q_values(batch.next_observations)
            if batch.next_masks is not None:
                online_q = np.where(batch.next_masks, online_q, -np.inf)
            chosen = online_q.argmax(axis=-1)
            # Q-hat at the chosen action only: each row of the network is computed on its own, so
            # these are the numbers Q-hat of every action gives there (tested), at 1/n_actions the cost.
            inputs = self.target.state_action(batch.next_observations, chosen)
            next_value, _ = self.target.forward(inputs, keep=False)
            if batch.next_masks is not None:
                allowed = np.take_along_axis(batch.next_masks, chosen[..., None], axis=-1)[..., 0]
                next_value = np.where(allowed, next_value, -np.inf)
        else:
            next_q = self.target.all_q_values(batch.next_observations)
            if batch.next_masks is not None:
                next_q = np.where(batch.next_masks, next_q, -np.inf)
            next_value = next_q.max(axis=-1)
        return batch.rewards + batch.discounts * next_value

    def loss_gradient(self, td_error: np.ndarray) -> np.ndarray:
        """d loss / d Q for the minibatch mean of (y - Q)^2 (mse) or of Huber(y - Q) with delta 1."""
        n = td_error.shape[1]
        if self.cfg.loss == "huber":
            return -np.clip(td_error, -1.0, 1.0) / n
        return -2.0 * td_error / n

    def update(self) -> tuple[np.ndarray, np.ndarray]:
        """`updates_per_iteration` gradient steps, each on a fresh minibatch from D. Returns the last
        minibatch's TD errors and Q values (K, B), for logging (and for the harness's divergence
        check, which is why floating-point overflow is left to it instead of warned about here)."""
        with np.errstate(over="ignore", invalid="ignore"):
            return self._update()

    def learning_rate(self) -> float:
        """lr, decayed linearly to lr * lr_final_fraction over the run's gradient steps."""
        done = min(1.0, self.updates / self._total_updates)
        return self.cfg.lr * (1.0 - (1.0 - self.cfg.lr_final_fraction) * done)

    def _update(self) -> tuple[np.ndarray, np.ndarray]:
        if self.online.fused and self.cfg.update == "minibatch":
            return self._fused_update()
        for _ in range(self.cfg.updates_per_iteration):
            if self.cfg.lr_final_fraction != 1.0:
                self.optimizer.lr = self.learning_rate()
            batch = self.memory.sample(self.cfg.minibatch_size, self.cfg.replacement)
            target = self.targets(batch)
            state_action = self.online.state_action(batch.observations, batch.actions)
            if self.cfg.update == "per_sample":  # the released code: one step per transition
                for j in range(state_action.shape[1]):
                    q_j, inputs = self.online.forward(state_action[:, j : j + 1])
                    error_j = target[:, j : j + 1] - q_j
                    self.optimizer.step(self.online.backward(inputs, self.loss_gradient(error_j)))
                q_values, _ = self.online.forward(state_action)
                td_error = target - q_values
            else:
                q_values, inputs = self.online.forward(state_action)
                td_error = target - q_values
                # Seeds share no parameter, so this is K separate gradient steps.
                self.optimizer.step(self.online.backward(inputs, self.loss_gradient(td_error)))
            self.updates += 1
        return td_error, q_values

    def _fused_update(self) -> tuple[np.ndarray, np.ndarray]:
        """The same steps as `_update`'s minibatch branch (targets, Q(s, a), the loss gradient), each
        one compiled call for all seeds (kernels.minibatch_update) reading the minibatch straight from
        D, then the optimizer's one compiled pass."""
        from . import kernels  # numba only where the fast engine runs

        cfg, memory, online, target = self.cfg, self.memory, self.online, self.target
        k, b = len(self.seeds), cfg.minibatch_size
        td_error, q_values = np.empty((k, b), np.float32), np.empty((k, b), np.float32)
        masks = memory.next_masks if memory.next_masks is not None else self._no_masks
        for _ in range(cfg.updates_per_iteration):
            if cfg.lr_final_fraction != 1.0:
                self.optimizer.lr = self.learning_rate()
            index = memory.indices(b, cfg.replacement)
            kernels.minibatch_update(
                *online.kernel_args, *target.kernel_args, *online.grad_args,
                memory.observations, memory.actions, memory.rewards, memory.next_observations,
                memory.discounts, masks, memory.next_masks is not None, index, online.state_scale,
                online.actions_scaled, cfg.double, cfg.loss == "huber", td_error, q_values,
            )  # fmt: skip
            self.optimizer.step(online.grad)
            self.updates += 1
        return td_error, q_values

    _no_masks = np.ones((1, 1, 1), dtype=bool)

    def update_target(self) -> None:
        """Q-hat = Q (target_tau = 1), or the soft update with target_tau."""
        self.target.copy_from(self.online, self.cfg.target_tau)

    # ------------------------------------------------------------------------- checkpoints

    def state_dict(self) -> dict:
        return {
            "engine": self.engine,
            "q": self.q.state_dict(),
            "q_target": self.q_target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "memory": self.memory.state_dict(),
            "explore_rngs": [rng.bit_generator.state for rng in self.explore_rngs],
            "n_step_pending": self.n_step.pending if self.n_step is not None else [],
            "updates": self.updates,
        }

    def load_state_dict(self, state: dict) -> None:
        saved = state.get("engine", "fast")  # checkpoints from before the torch engine: the fast one
        if saved != self.engine:
            raise ValueError(
                f"agent.engine={self.engine!r} cannot load a checkpoint of agent.engine={saved!r}"
            )
        self.q.load_state_dict(state["q"])
        self.q_target.load_state_dict(state["q_target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.memory.load_state_dict(state["memory"])
        for rng, s in zip(self.explore_rngs, state["explore_rngs"]):
            rng.bit_generator.state = s
        if self.n_step is not None:
            self.n_step.pending = list(state["n_step_pending"])
        self.updates = int(state["updates"])
