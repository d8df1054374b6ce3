"""The robot as a physical one would differ from its model: perturbations, on either backend.

`Perturbation` holds what can be off, each 0 (or 1 for a scale) when exact:

- velocity_scale, velocity_noise: the joints execute scale x the commanded velocity, plus Gaussian
  noise of velocity_noise x a_max per joint and action (a servo's gain error and jitter);
- latency: seconds, a multiple of t_interval: the joints execute the action chosen latency /
  t_interval actions earlier (none before the first: they hold still);
- angle_quantum: the observed joint angles are rounded to multiples of it (the released code's
  physical robot read +-40 degrees in 10-degree steps);
- pose_noise: Gaussian noise (length units and radians) on the observed heading and on the measured
  dx, dtheta and heading the reward is computed from (a tracking camera);
- drag_ratio_error, link_length_error: the robot's drag ratio (swimmer) and link lengths are
  (1 + error) times the model's (`perturbed_kwargs`; a model mismatch, fixed for a run).

`PerturbedVectorEnv(env, perturbation, seed)` wraps a SnakeVectorEnv or MujocoSwimmerVectorEnv (built
with `perturbed_kwargs`), so training, evaluation and the robustness study
(snake_dqn.apps.robustness) use the same wrapper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class Perturbation:
    velocity_scale: float = 1.0
    velocity_noise: float = 0.0
    latency: float = 0.0
    angle_quantum: float = 0.0
    pose_noise: float = 0.0
    drag_ratio_error: float = 0.0
    link_length_error: float = 0.0

    def check(self, t_interval: float) -> None:
        """ValueError naming the key and the value for a setting out of range."""
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"perturbation.{f.name}={value!r} is invalid: must be a finite number")
        for name in ("velocity_noise", "latency", "angle_quantum", "pose_noise"):
            if getattr(self, name) < 0:
                raise ValueError(f"perturbation.{name}={getattr(self, name)!r} is invalid: must be >= 0")
        if self.velocity_scale <= 0:
            raise ValueError(
                f"perturbation.velocity_scale={self.velocity_scale!r} is invalid: must be positive"
            )
        for name in ("drag_ratio_error", "link_length_error"):
            if getattr(self, name) <= -1:
                raise ValueError(f"perturbation.{name}={getattr(self, name)!r} is invalid: must be > -1")
        steps = self.latency / t_interval
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(
                f"perturbation.latency={self.latency!r} is invalid: "
                f"must be a multiple of t_interval={t_interval!r}"
            )

    @property
    def exact(self) -> bool:
        return self == Perturbation()


def make_perturbation(values: dict | Perturbation | None) -> Perturbation:
    if isinstance(values, Perturbation):
        return values
    values = dict(values or {})
    known = [f.name for f in fields(Perturbation)]
    for key, value in values.items():
        if key not in known:
            raise ValueError(f"perturbation.{key}={value!r} is not a perturbation (known: {known})")
    return Perturbation(**values)


def perturbed_kwargs(env_kwargs: dict, perturbation: Perturbation) -> dict:
    """SnakeEnv arguments with the model mismatch applied to the robot's parameters."""
    robot_kwargs = dict(env_kwargs.get("robot_kwargs") or {})
    if perturbation.link_length_error:
        robot_kwargs["link_length"] = robot_kwargs.get("link_length", 1.0) * (
            1 + perturbation.link_length_error
        )
    if perturbation.drag_ratio_error:
        if env_kwargs.get("robot") != "swimmer":
            raise ValueError(
                f"perturbation.drag_ratio_error={perturbation.drag_ratio_error!r} is invalid: "
                f"the {env_kwargs.get('robot')} robot has no drag ratio"
            )
        robot_kwargs["drag_ratio"] = robot_kwargs.get("drag_ratio", 2.0) * (1 + perturbation.drag_ratio_error)
    return {**env_kwargs, "robot_kwargs": robot_kwargs}


#: what domain randomisation may draw per copy and episode (the others change the robot or the timing)
RANDOMIZABLE = ("velocity_scale", "velocity_noise", "angle_quantum", "pose_noise")


def check_ranges(randomize: dict, t_interval: float) -> dict[str, tuple[float, float]]:
    """{name: (low, high)} for domain randomisation; ValueError naming the key and the value."""
    ranges = {}
    for name, bounds in dict(randomize or {}).items():
        if name not in RANDOMIZABLE:
            raise ValueError(f"randomize.{name}={bounds!r} is invalid: randomisable are {list(RANDOMIZABLE)}")
        try:
            low, high = (float(v) for v in bounds)
        except (TypeError, ValueError):
            raise ValueError(f"randomize.{name}={bounds!r} is invalid: must be [low, high]") from None
        if not low <= high:
            raise ValueError(f"randomize.{name}={bounds!r} is invalid: must be [low, high] with low <= high")
        for value in (low, high):
            try:
                Perturbation(**{name: value}).check(t_interval)
            except ValueError as error:
                reason = str(error).split(" is invalid: ", 1)[-1]
                raise ValueError(f"randomize.{name}={bounds!r} is invalid: {value!r} {reason}") from None
        ranges[name] = (low, high)
    return ranges


class PerturbedVectorEnv:
    """A vector env whose joints, sensors and timing are perturbed; every other attribute is the
    wrapped env's (robot, action_values, alpha, pose, get_state, ...). Each copy k draws from its own
    generator (seeded by seeds[k]), so copy k of K is the one-copy wrapper with that seed. With
    `randomize` ({name: (low, high)}), every reset draws those parameters anew per copy, uniformly."""

    def __init__(
        self, env, perturbation: Perturbation, seed: int | list[int] = 0, randomize: dict | None = None
    ):
        perturbation.check(env.t_interval)
        self.env, self.perturbation = env, perturbation
        self.ranges = check_ranges(randomize, env.t_interval)
        n = env.num_envs
        seeds = [int(seed) + k for k in range(n)] if isinstance(seed, (int, np.integer)) else list(seed)
        self.rngs = [np.random.default_rng([s, 0x9E27]) for s in seeds]
        #: the per-copy values of the randomisable parameters (fixed, or drawn at each reset)
        self.values = {name: np.full(n, float(getattr(perturbation, name))) for name in RANDOMIZABLE}
        self._delay = int(round(perturbation.latency / env.t_interval))
        self._queue: list[np.ndarray] = []
        self._a_max = float(np.abs(env.action_values).max())
        env.velocity_hook = self._executed

    def __getattr__(self, name):
        return getattr(self.env, name)

    def _normal(self, sigma: np.ndarray, size: int) -> np.ndarray:
        """(K, size) draws, copy k from its own generator, only where its sigma is not 0."""
        out = np.zeros((len(sigma), size))
        for k in np.flatnonzero(sigma):
            out[k] = self.rngs[k].normal(0.0, sigma[k], size)
        return out

    def _executed(self, commanded: np.ndarray) -> np.ndarray:
        if self._delay:
            self._queue.append(commanded)
            commanded = self._queue.pop(0) if len(self._queue) > self._delay else np.zeros_like(commanded)
        executed = commanded * self.values["velocity_scale"][:, None]
        return executed + self._normal(self.values["velocity_noise"] * self._a_max, executed.shape[1])

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        n = self.env.robot.n_joints
        obs = np.array(obs, dtype=np.float32)
        quantum = self.values["angle_quantum"]
        if quantum.any():
            q = np.where(quantum > 0, quantum, 1.0)[:, None]
            obs[:, :n] = np.where(quantum[:, None] > 0, np.round(obs[:, :n] / q) * q, obs[:, :n])
        if obs.shape[1] > n:
            obs[:, n] += self._normal(self.values["pose_noise"], 1)[:, 0].astype(np.float32)
        return obs

    def reset(self, **kwargs):
        self._queue = []
        for name, (low, high) in self.ranges.items():
            self.values[name] = np.array([rng.uniform(low, high) for rng in self.rngs])
        obs, info = self.env.reset(**kwargs)
        return self._observe(obs), info

    def step(self, actions):
        obs, rewards, terminated, truncated, info = self.env.step(actions)
        sigma = self.values["pose_noise"]
        if sigma.any():  # the reward as the camera measures the motion
            noise = self._normal(sigma, 3)
            rewards = self.env.reward_fn(
                info["dx"] + noise[:, 0], info["dtheta"] + noise[:, 1], info["theta"] + noise[:, 2]
            )
        return self._observe(obs), rewards, terminated, truncated, info

    def get_state(self) -> dict:
        return {
            "env": self.env.get_state(),
            "rngs": [rng.bit_generator.state for rng in self.rngs],
            "values": {k: v.copy() for k, v in self.values.items()},
            "queue": [q.copy() for q in self._queue],
        }

    def set_state(self, state: dict) -> None:
        self.env.set_state(state["env"])
        for rng, s in zip(self.rngs, state["rngs"]):
            rng.bit_generator.state = s
        self.values = {k: np.asarray(v).copy() for k, v in state["values"].items()}
        self._queue = [np.asarray(q).copy() for q in state["queue"]]


# ------------------------------------------------------------------------------ robustness curves
