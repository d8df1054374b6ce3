"""The agent of Algorithm 1's loop: act, observe, update, and its state for checkpoints.

`DQNAgent` holds the replay memory D, the exploration generators and the learner (Q, Q-hat, the
loss and the optimizer, behind snake_dqn.dqn.learner.Learner) for K seeds in lockstep; what it
writes here is the same for every learner. Every variant of DQN the package studies is an option of
`AgentConfig`, read here or by the learner; with the defaults this is Algorithm 1 with Table 1's
settings:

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

from .learner import AGENT_KEYS, Learner, learner_state, make_learner
from .replay import DeviceReplayMemory, ReplayMemory
from .schedule import epsilon_at


def input_scale(env, a_max: float) -> np.ndarray:
    """Factors that bring every input of Q(s, a) to [-1, 1]: the env's own factors for its
    observation (`observation_scale`: joint angles by their largest limit, theta by pi in the
    package's envs), then the joint velocities (the action values' columns) by a_max."""
    scale = getattr(env, "observation_scale", None)
    if scale is None:
        raise ValueError(
            "agent.scale_inputs=true needs an env with an observation_scale attribute "
            f"(the factors that bring its observation to [-1, 1]); {type(env).__name__} has none"
        )
    n_joints = np.shape(env.action_values)[1]
    return np.concatenate([np.asarray(scale, dtype=float), np.full(n_joints, 1.0 / a_max)])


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
    """Algorithm 1's agent on any learner: epsilon-greedy acting, null-action masks (the env's
    `action_masks`), replay, n-step returns, symmetry images, the generators of each seed, the
    learning-rate schedule and the checkpoint state; the learner (make_learner's, or `learner`)
    does the updates.

    Args:
        agent: the AgentConfig.
        env: the vector env (snake_dqn.common.interfaces.LearnerEnv).
        seeds: one learner per seed.
        augmenter: the maps of agent.symmetry (snake_dqn.envs.symmetry.Augmenter), or None.
        learner: a Learner class or factory called as a `agent.learner._target_` is, instead of
            the config's.
    """

    def __init__(self, agent, env, seeds: list[int], augmenter=None, learner=None):
        self.cfg = agent
        self.seeds = list(seeds)
        obs_dim = env.single_observation_space.shape[0]
        scale = input_scale(env, agent.a_max) if agent.scale_inputs else None
        self.updates = 0  # gradient steps taken (per seed)
        iterations = agent.episodes * agent.iterations_per_episode
        self._total_updates = max(1, (iterations - agent.replay_start + 1) * agent.updates_per_iteration)
        args = (obs_dim, np.asarray(env.action_values), self.seeds, scale)
        if learner is None:
            self.learner: Learner = make_learner(agent, *args)
        else:
            self.learner = learner(agent=agent, n_state=args[0], action_values=args[1], seeds=args[2],
                                   input_scale=scale)  # fmt: skip
        self._env = env
        n_actions = len(env.action_values)
        masks = n_actions if agent.mask_null_actions else None
        device = str(getattr(agent, "device", "cpu"))
        if device == "cpu":
            self.memory = ReplayMemory(agent.memory_size, obs_dim, self.seeds, masks)
        else:  # the torch engine's minibatches gathered on the device: indices go across
            self.memory = DeviceReplayMemory(agent.memory_size, obs_dim, self.seeds, masks, device)
        self.explore_rngs = [np.random.default_rng([s, 0xE95]) for s in self.seeds]
        self.n_step = NStepBuffer(agent.n_step, agent.gamma) if agent.n_step > 1 else None
        #: the maps of agent.symmetry (snake_dqn.envs.symmetry.Augmenter, made by the run layer's
        #: build_agent): each stored transition's images are stored too
        self.augmenter = augmenter
        #: the last observations masked (a copy) and their mask: s' of a transition is the next s acted on
        self._masked: tuple = (None, None)
        self._ready = False  # D holds replay_start transitions of every seed (it never shrinks)
        if agent.symmetry and augmenter is None:
            raise ValueError(f"agent.symmetry={list(agent.symmetry)} needs an augmenter (run.learner)")

    @property
    def engine(self) -> str:
        return self.learner.engine

    @property
    def q(self):
        """The learner's online Q function (snake_dqn.common.interfaces.QFunction)."""
        return self.learner.q

    online = q  #: the harness's name for it

    # ------------------------------------------------------------------------------ acting

    def epsilon(self, t: int) -> float:
        """Epsilon of iteration t under the configured schedule (the one place it is computed)."""
        a = self.cfg
        schedule, length = a.epsilon_schedule, a.epsilon_linear_iterations
        return epsilon_at(t, a.epsilon_start, a.epsilon_decay, a.epsilon_min, schedule, length)

    def allowed(self, obs: np.ndarray) -> np.ndarray | None:
        """(..., n_actions) the actions that do something at obs (the env's `action_masks`), or None
        when every action is allowed (mask_null_actions off)."""
        if not self.cfg.mask_null_actions:
            return None
        seen, masks = self._masked
        if seen is not None and seen.shape == np.shape(obs) and np.array_equal(seen, obs):
            return masks  # the s' stored last is the s acted on now: its mask computed once
        masks = self._env.action_masks(obs)
        self._masked = (np.array(obs, copy=True), masks)
        return masks

    def act(self, obs: np.ndarray, epsilon: float) -> np.ndarray:
        """Epsilon-greedy per seed: each seed draws from its own generator, in the same order every time."""
        allowed = self.allowed(obs)
        actions = np.array(self.q.greedy(obs, allowed), dtype=np.int64)
        n = len(self.q.action_values)
        for k, rng in enumerate(self.explore_rngs):  # seed k: its uniform, then its random action
            if rng.random() < epsilon:
                if allowed is None:
                    actions[k] = rng.integers(n)
                else:  # uniform over the allowed actions
                    choices = np.flatnonzero(allowed[k])
                    actions[k] = choices[rng.integers(len(choices))]
        return actions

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
        if not self._ready:
            self._ready = len(self.memory) >= self.cfg.replay_start
        return self._ready

    def learning_rate(self) -> float:
        """lr, decayed linearly to lr * lr_final_fraction over the run's gradient steps."""
        if self.cfg.lr_final_fraction == 1.0:
            return self.cfg.lr
        done = min(1.0, self.updates / self._total_updates)
        return self.cfg.lr * (1.0 - (1.0 - self.cfg.lr_final_fraction) * done)

    def update(self) -> tuple[np.ndarray, np.ndarray]:
        """`updates_per_iteration` learner updates, each on a fresh minibatch from D. Returns the last
        minibatch's TD errors and Q values (K, B), for logging (and for the harness's divergence
        check, which is why floating-point overflow is left to it instead of warned about here)."""
        cfg = self.cfg
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(cfg.updates_per_iteration):
                index = self.memory.indices(cfg.minibatch_size, cfg.replacement)
                td_error, q_values = self.learner.update(self.memory, index, self.learning_rate())
                self.updates += 1
        return td_error, q_values

    def update_target(self) -> None:
        """Q-hat = Q (target_tau = 1), or the soft update with target_tau."""
        self.learner.sync_target(self.cfg.target_tau)

    # ------------------------------------------------------------------------- checkpoints

    def state_dict(self) -> dict:
        learner = self.learner.state_dict()
        if set(learner) & set(AGENT_KEYS):
            raise ValueError(f"a learner's state must not use the agent's keys {sorted(AGENT_KEYS)}")
        return {
            "engine": self.engine,
            **learner,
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
        self.learner.load_state_dict(learner_state(state))
        self.memory.load_state_dict(state["memory"])
        self._ready, self._masked = False, (None, None)
        for rng, s in zip(self.explore_rngs, state["explore_rngs"]):
            rng.bit_generator.state = s
        if self.n_step is not None:
            self.n_step.pending = list(state["n_step_pending"])
        self.updates = int(state["updates"])
