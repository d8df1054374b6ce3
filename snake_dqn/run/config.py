"""Structured configuration of a training run (Hydra ConfigStore) and its validation.

Every field of `AgentConfig` defaults to Table 1 of the paper; the robot groups carry §5.1's seconds
per action. `validate` checks a composed config before any work starts and raises `ConfigError`
naming the key and the value.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from ..common.paper import HIDDEN, TABLE1
from ..envs import TASKS
from ..envs.snake_env import ROBOTS


class Choice(str, Enum):
    """A string option of the schema: Hydra and OmegaConf take its values by name and refuse others,
    and a member compares equal to, and prints as, its value ("adam" == Optimizer.adam)."""

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


class Backend(Choice):
    kinematic = "kinematic"
    mujoco = "mujoco"


class Update(Choice):
    minibatch = "minibatch"
    per_sample = "per_sample"


class Optimizer(Choice):
    rmsprop = "rmsprop"
    adam = "adam"


class Loss(Choice):
    mse = "mse"
    huber = "huber"


class EpsilonSchedule(Choice):
    exponential = "exponential"
    linear = "linear"


class Start(Choice):
    random = "random"
    fixed = "fixed"
    weakest = "weakest"


class Init(Choice):
    torch = "torch"
    glorot = "glorot"


class Engine(Choice):
    fast = "fast"
    torch = "torch"


@dataclass(frozen=True)
class Check:
    """A field's own constraint, kept with the field: `holds(value)`, and what the one-line message
    says when it does not (`<key>=<value> is invalid: <expected>`)."""

    holds: Callable[[Any], bool]
    expected: str


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


POSITIVE = Check(lambda v: _finite(v) and v > 0, "must be positive")
POSITIVE_INTEGER = Check(lambda v: v >= 1, "must be a positive integer")
AT_LEAST_ONE = Check(lambda v: v >= 1, "must be >= 1")
NOT_NEGATIVE = Check(lambda v: _finite(v) and v >= 0, "must be >= 0")
SEED = Check(lambda v: 0 <= v < 2**32, "must lie in [0, 2**32)")


def interval(low: float, high: float, closed: str) -> Check:
    """A value in an interval; `closed` names the closed ends: "", "low", "high" or "both"."""
    above = (lambda v: v >= low) if closed in ("low", "both") else (lambda v: v > low)
    below = (lambda v: v <= high) if closed in ("high", "both") else (lambda v: v < high)
    left, right = "[" if closed in ("low", "both") else "(", "]" if closed in ("high", "both") else ")"
    return Check(
        lambda v: _finite(v) and above(v) and below(v), f"must lie in {left}{low:g}, {high:g}{right}"
    )


def setting(default=MISSING, help: str = "", *, factory=None, check: Check | None = None):
    """A schema field with its documentation (what --help and the configuration reference show) and
    its own constraint, if any (`validate` runs every field's once)."""
    metadata = {"help": help, "check": check}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


class ConfigError(ValueError):
    """A configuration value that cannot be used; the message names the key and the value."""


@dataclass
class RobotConfig:
    name: str = setting(
        MISSING, '"wheeled" or "swimmer"', check=Check(lambda v: v in ROBOTS, f"one of {sorted(ROBOTS)}")
    )
    t_interval: float = setting(
        MISSING, "seconds per action (§5.1: 2 s wheeled, 4 s swimmer)", check=POSITIVE
    )
    link_length: float = setting(
        MISSING, "the released code's lengths: 2 (wheeled), 4 (swimmer)", check=POSITIVE
    )
    params: dict[str, Any] = setting(
        factory=dict,
        help="extra constructor arguments of the robot (singularity_margin, n_links, drag_ratio, "
        "reference_link, ...)",
    )
    backend: Backend = setting(
        Backend.kinematic,
        '"kinematic": the exact reconstruction of Eqs. 4-5; "mujoco": the robot simulated in MuJoCo '
        "(snake_dqn/physics/, the physics extra), scored against the kinematic optimum",
    )
    physics: dict[str, Any] = setting(
        factory=dict,
        help="the MuJoCo model's parameters (snake_dqn.physics.PhysicsParams: link_mass, link_radius, "
        "timestep, servo_kp, servo_kv, torque_limit; the wheeled snake's WheeledPhysicsParams adds "
        "wheel_radius, wheel_mass, wheel_track, friction)",
    )
    perturbation: dict[str, Any] = setting(
        factory=dict,
        help="the robot perturbed during training (snake_dqn.envs.perturb.Perturbation's fields: "
        "velocity_scale, velocity_noise, latency, angle_quantum, pose_noise, drag_ratio_error, "
        "link_length_error); evaluations stay on the exact robot",
    )
    randomize: dict[str, Any] = setting(
        factory=dict,
        help="domain randomisation: {name: [low, high]} drawn per seed at every episode's start, for "
        "velocity_scale, velocity_noise, angle_quantum, pose_noise",
    )


@dataclass
class TaskConfig:
    name: str = setting(
        MISSING,
        "forward, backward, rotate_left or rotate_right",
        check=Check(lambda v: v in TASKS, f"one of {list(TASKS)}"),
    )
    c1: float = setting(10.0, "weight of delta_x (Eq. 8) or delta_theta (Eq. 10)", check=NOT_NEGATIVE)
    c2: float = setting(10.0, "weight of the zero-displacement penalty P0", check=NOT_NEGATIVE)
    c3: float = setting(1.0, "weight of R_theta (Eq. 9), translation only", check=NOT_NEGATIVE)
    eval_duration: float = setting(
        MISSING,
        "seconds of a greedy evaluation rollout (§5.1: 200 translation, 400 rotation)",
        check=POSITIVE,
    )
    latency: int = setting(
        0,
        "actions of latency: the action chosen at step t runs at step t + latency, in training and "
        "evaluation (snake_dqn.envs.delay; the pending actions hold the joints still at an episode's start)",
        check=Check(lambda v: v >= 0, "a whole number of actions >= 0"),
    )
    latency_aware: bool = setting(
        True, "the observation carries the pending actions (the delay MDP); false: the robot's state alone"
    )
    latency_choices: list[int] = setting(
        factory=list,
        help="a delay drawn per episode: each episode of each seed trains at a latency drawn uniformly "
        "from these (a generator of (seed, episode)), the delay-aware observation sized for the largest "
        "and carrying the episode's latency, so one policy serves them all; task.latency, one of them, "
        "is then the evaluations' latency (the final one also scores each of them: "
        "eval.fraction_by_latency). Empty: task.latency alone",
        check=Check(
            lambda v: (
                all(isinstance(k, int) and not isinstance(k, bool) and k >= 0 for k in v)
                and len(set(v)) == len(v)
            ),
            "distinct whole numbers of actions >= 0",
        ),
    )


@dataclass
class AgentConfig:
    memory_size: int = setting(TABLE1["memory_size"], "N_memory, replay memory size", check=POSITIVE_INTEGER)
    episodes: int = setting(TABLE1["episodes"], "M, total number of episodes", check=POSITIVE_INTEGER)
    iterations_per_episode: int = setting(
        TABLE1["iterations_per_episode"], "T, iterations per episode", check=POSITIVE_INTEGER
    )
    epsilon_start: float = setting(TABLE1["epsilon_start"], "epsilon_0")
    epsilon_decay: float = setting(
        TABLE1["epsilon_decay"], "tau_decay, multiplied in once per iteration", check=interval(0, 1, "high")
    )
    epsilon_min: float = setting(0.1, "floor of epsilon (the released code's; Table 1 is silent)")
    replay_start: int = setting(
        TABLE1["replay_start"], "C_memory, transitions stored before learning starts", check=POSITIVE_INTEGER
    )
    minibatch_size: int = setting(TABLE1["minibatch_size"], "N_minibatch", check=POSITIVE_INTEGER)
    gamma: float = setting(
        TABLE1["gamma"],
        "discount factor",
        check=Check(lambda v: 0 < v < 1, "must lie in (0, 1): the yardstick solves the discounted MDP"),
    )
    target_update: int = setting(
        TABLE1["target_update"], "C_update, iterations between copies Q -> Q-hat", check=POSITIVE_INTEGER
    )
    a_max: float = setting(TABLE1["a_max"], "maximum joint velocity (rad/s)", check=POSITIVE)
    a_interval: float = setting(TABLE1["a_interval"], "joint velocity discretization", check=POSITIVE)
    lr: float = setting(TABLE1["lr"], "learning rate (of RMSprop, Table 1, or of Adam)", check=POSITIVE)
    lr_final_fraction: float = setting(
        1.0,
        "the learning rate of the last gradient step as a fraction of `lr`, reached linearly over the"
        " run (1: constant, Table 1)",
        check=interval(0, 1, "both"),
    )
    rmsprop_alpha: float = setting(
        0.9, "RMSprop smoothing (Keras' rho, which the authors used)", check=interval(0, 1, "")
    )
    rmsprop_eps: float = setting(1e-7, "RMSprop epsilon (Keras' default)", check=POSITIVE)
    hidden: list[int] = setting(
        factory=lambda: list(HIDDEN),
        help="hidden ReLU layer sizes (§4.3)",
        check=Check(
            lambda v: len(v) >= 1 and all(h >= 1 for h in v), "must be one or more positive layer sizes"
        ),
    )  # ---- DQN's parts as switches (snake_dqn/dqn/agent.py); each default is Algorithm 1 / Table 1.
    update: Update = setting(
        Update.minibatch,
        '"minibatch": one gradient step on the minibatch mean (Algorithm 1); "per_sample": one step '
        "per transition of the minibatch (the released code)",
    )
    updates_per_iteration: int = setting(
        1, "gradient steps (each on a fresh minibatch) per iteration", check=POSITIVE_INTEGER
    )
    optimizer: Optimizer = setting(Optimizer.rmsprop, '"rmsprop" (Table 1) or "adam"')
    adam_eps: float = setting(1e-8, "Adam's epsilon (torch's default)", check=POSITIVE)
    loss: Loss = setting(Loss.mse, '"mse" (Algorithm 1) or "huber" (delta 1)')
    double: bool = setting(False, "Double DQN target: Q-hat(s', argmax_a Q(s', a))")
    n_step: int = setting(1, "n-step returns (1: Algorithm 1)", check=POSITIVE_INTEGER)
    scale_inputs: bool = setting(
        False,
        "scale every network input to [-1, 1]: joint angles by their limits, theta by pi, velocities "
        "by a_max",
    )
    replacement: bool = setting(
        True, "minibatches drawn with replacement (False: distinct, as random.sample)"
    )
    target_tau: float = setting(
        1.0,
        "at each target update Q-hat <- tau Q + (1 - tau) Q-hat (1: a copy)",
        check=interval(0, 1, "high"),
    )
    epsilon_schedule: EpsilonSchedule = setting(
        EpsilonSchedule.exponential,
        '"exponential": epsilon_0 tau_decay^t (Table 1); "linear": to epsilon_min in '
        "epsilon_linear_iterations",
    )
    epsilon_linear_iterations: int = setting(2500, "length of the linear schedule", check=POSITIVE_INTEGER)
    reward_scale: float = setting(
        1.0, "stored rewards are multiplied by this (the env's rewards are not)", check=POSITIVE
    )
    symmetry: list[str] = setting(
        factory=list,
        help="augment each stored transition by these maps of snake_dqn/envs/symmetry.py: time_reversal, "
        "mirror",
    )
    heading_relabels: int = setting(
        0,
        "store each transition also at this many other headings, evenly spaced (SE(2) invariance: the same "
        "body motion, the env's reward of the rotated displacement; snake_dqn.envs.symmetry.Augmenter)",
        check=Check(lambda v: v >= 0, "a whole number >= 0"),
    )
    start: Start = setting(
        Start.random,
        '"random": each episode from joint angles uniform over the box (Algorithm 1\'s random s_1); '
        '"fixed": from the start shape and theta 0, as the released code; "weakest": after the first '
        "episode, a share (agent.weakest_start_share) of each seed's episodes from the lattice joint "
        "state where its current greedy policy scores worst against the optimum, the rest random "
        "(snake_dqn.run.starts)",
    )
    weakest_start_share: Optional[float] = setting(  # noqa: UP045 (OmegaConf reads typing's Optional)
        None,
        "agent.start=weakest: the chance that a seed's episode starts at its weakest start, the rest "
        "as agent.start=random (unset: 0.5; set with another agent.start: refused)",
        check=Check(lambda v: v is None or (_finite(v) and 0 <= v <= 1), "must lie in [0, 1]"),
    )
    init: Init = setting(Init.torch, 'initial weights: "torch" (torch.nn.Linear) or "glorot" (Keras\' Dense)')
    mask_null_actions: bool = setting(
        False,
        "choose only among actions that change the joint state (epsilon-greedy's random and greedy "
        "choices, the TD target's max, the evaluation): an action pinned at a joint limit or rejected"
        " by the singularity guard leaves the robot where it is (SnakeEnv.action_masks)",
    )
    engine: Engine = setting(
        Engine.fast,
        '"fast": the compiled kernels of snake_dqn/dqn/fast_engine.py (the paper\'s MLP only); '
        '"torch": autograd and torch.optim (snake_dqn/dqn/torch_engine.py), the reference, any '
        "network",
    )
    network: Any = setting(
        None,
        "a Hydra `_target_` node of a callable (n_inputs, n_state, n_actions) -> torch.nn.Module for "
        "one seed (agent.engine=torch; snake_dqn/networks/ has examples); unset: the paper's 50/10 "
        "network",
    )
    learner: Any = setting(
        None,
        "a Hydra `_target_` node of a learner class of your own (snake_dqn.dqn.learner.Learner), "
        "built with agent, n_state, action_values, seeds, input_scale and the node's other keys; "
        "unset: agent.engine's",
    )
    device: str = setting(
        "cpu",
        'where the torch engine keeps the networks, the optimizer state and the replay memory: "cpu",'
        ' or "cuda" ("cuda:N") where torch sees a GPU (the fast engine runs on the CPU)',
        check=Check(
            lambda v: v in ("cpu", "cuda") or (v.startswith("cuda:") and v[5:].isdigit()),
            "one of ['cpu', 'cuda', 'cuda:N']",
        ),
    )


@dataclass
class TrainConfig:
    robot: RobotConfig = field(default_factory=RobotConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    agent: AgentConfig = field(default_factory=AgentConfig)
    seed: int = setting(0, "the run's seed when `seeds` is empty", check=SEED)
    seeds: list[int] = setting(factory=list, help="train these seeds in lockstep in one process")
    n_seeds: int = setting(0, "shorthand for seeds = [seed, ..., seed + n_seeds - 1]", check=NOT_NEGATIVE)
    eval_every: int = setting(
        250, "iterations between greedy evaluations during training (0: none)", check=NOT_NEGATIVE
    )
    eval_off_lattice_starts: int = setting(
        0,
        "the final evaluation also from this many random joint states off the lattice (the same for every "
        "run of a task), each against the optimum of the lattice reachable from it (seconds of solve each)",
        check=NOT_NEGATIVE,
    )
    checkpoint_every: int = setting(
        1000, "iterations between checkpoints (0: only at the end)", check=NOT_NEGATIVE
    )
    log_every: int = setting(
        50, "iterations between loss and Q-value scalars in TensorBoard", check=AT_LEAST_ONE
    )
    resume: bool = setting(False, "continue from checkpoint.pt in the run directory")
    progress: bool = setting(True, "tqdm bar (quiet anyway when stderr is not a terminal)")
    torch_threads: int = setting(
        1,
        "a training's threads: torch's intra-op threads and the BLAS libraries' (numpy's and scipy's"
        " OpenBLAS); the network is tiny, more only add overhead",
        check=AT_LEAST_ONE,
    )
    write_gait_figure: bool = setting(True, "gait.png at the end of training")
    tag: str = setting("", "a name for this configuration in reports (conf/variant/ files set it)")


#: the schema's nested groups
_NESTED = {"robot": RobotConfig, "task": TaskConfig, "agent": AgentConfig}

#: conf/ at the top of the repository, as an absolute path (Hydra apps and scripts find it anywhere).
CONFIG_DIR = str(Path(__file__).resolve().parents[2] / "conf")


def field_docs() -> dict[str, str]:
    """Each schema key's documentation, from its field's metadata (`setting`): the single source of
    --help and of the configuration reference (docs/configuration.md)."""
    import dataclasses

    docs = {}
    for prefix, schema in (
        ("robot.", RobotConfig),
        ("task.", TaskConfig),
        ("agent.", AgentConfig),
        ("", TrainConfig),
    ):
        for f in dataclasses.fields(schema):
            if f.default_factory in (RobotConfig, TaskConfig, AgentConfig):
                continue  # a group
            docs[prefix + f.name] = f.metadata.get("help", "")
    return docs


def configuration_reference() -> str:
    """docs/configuration.md: every key of the schema with its type, default and documentation, by
    group (`python -m snake_dqn.run.config > docs/configuration.md` writes it; a test keeps it current)."""
    import dataclasses

    out = [
        "# Configuration reference",
        "",
        "Every key `python -m snake_dqn.train` accepts, from the schema's own documentation",
        "(`snake_dqn/run/config.py`; `python -m snake_dqn.train --help` prints the same). The groups",
        "robot and task are chosen with `robot=wheeled|swimmer` and `task=forward|backward|rotate_left|",
        "rotate_right` (conf/robot/, conf/task/); named configurations are `+variant=NAME` (conf/variant/)",
        "and sweeps `+experiment=NAME` (conf/experiment/).",
    ]
    for title, prefix, schema in (
        ("Run", "", TrainConfig),
        ("robot", "robot.", RobotConfig),
        ("task", "task.", TaskConfig),
        ("agent: DQN and Table 1's hyperparameters", "agent.", AgentConfig),
    ):
        out += ["", f"## {title}", "", "| key | type | default | what it is |", "|---|---|---|---|"]
        for f in dataclasses.fields(schema):
            if f.default_factory in (RobotConfig, TaskConfig, AgentConfig):
                continue
            if f.default is not dataclasses.MISSING:
                default = "(from the group)" if f.default is MISSING else repr(f.default)
            elif f.default_factory is not dataclasses.MISSING:
                default = repr(f.default_factory())
            else:
                default = ""
            kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
            choice = globals().get(kind)
            if isinstance(choice, type) and issubclass(choice, Choice):  # an option: its values
                kind, default = " \\| ".join(m.value for m in choice), str(f.default)
            text = f.metadata.get("help", "").replace("|", "\\|")
            out.append(f"| `{prefix}{f.name}` | `{kind}` | `{default}` | {text} |")
    return "\n".join(out) + "\n"


def help_text() -> str:
    """`python -m snake_dqn.train --help`: usage, the groups, and every key with its documentation."""
    docs = field_docs()
    width = max(len(k) for k in docs)
    lines = [
        "Train DQN (Algorithm 1 of Shi, Dear and Kelly 2020) on a kinematic snake robot.",
        "",
        "  python -m snake_dqn.train robot=swimmer task=forward seed=0",
        "  python -m snake_dqn.train -m +experiment=table1          (sweeps: conf/experiment/)",
        "  python -m snake_dqn.train +variant=reliable ...          (named configs: conf/variant/)",
        "",
        "The training budget is agent.episodes x agent.iterations_per_episode iterations.",
        "Unknown keys are refused, even with +key=value; the free-form dictionaries (robot.params,",
        "robot.physics, robot.perturbation, robot.randomize, agent.network) take any key, with or",
        "without +. Every key, with its documentation:",
        "",
    ]
    lines += [f"  {key:<{width}}  {doc}" for key, doc in docs.items() if doc != "(a group)"]
    lines += ["", "== Configuration groups ==", "$APP_CONFIG_GROUPS", "== Config ==", "$CONFIG"]
    return "\n".join(lines)


def register_configs() -> None:
    """The schema in Hydra's ConfigStore and the help resolver, once per process (storing the schema
    converts the whole dataclass tree: a tenth of a compose)."""
    store = ConfigStore.instance()
    if "train_schema.yaml" not in store.repo:
        store.store(name="train_schema", node=TrainConfig)
    if not OmegaConf.has_resolver("snake_dqn_help"):
        OmegaConf.register_new_resolver("snake_dqn_help", help_text)


def _free_form() -> tuple[str, ...]:
    """The schema's keys whose values are free-form (typed `dict[str, Any]` or `Any`): any sub-key
    may be set, with or without +, and the schema does not check their keys."""
    import dataclasses

    return tuple(
        f"{prefix}.{f.name}"
        for prefix, schema in _NESTED.items()
        for f in dataclasses.fields(schema)
        if f.type in ("Any", "dict[str, Any]")
    )


#: robot.params, robot.physics, robot.perturbation, robot.randomize, agent.network, agent.learner
FREE_FORM = _free_form()


def free_form_as_adds(argv: list[str]) -> list[str]:
    """A plain `key=value` under a free-form dictionary (FREE_FORM: robot.params, agent.network, ...)
    as `++key=value`, which sets the key or adds it: such a dictionary's keys are not in the schema,
    so Hydra would otherwise ask for `+`."""
    out = []
    for arg in argv:
        key = arg.split("=", 1)[0]
        if (
            "=" in arg
            and not arg.startswith(("+", "~", "-"))
            and key.startswith(tuple(p + "." for p in FREE_FORM))
        ):
            arg = f"++{arg}"
        out.append(arg)
    return out


def compose_train_config(overrides=()) -> DictConfig:
    """Compose the training config as `python -m snake_dqn.train OVERRIDES` would.

    For scripts, notebooks and tests: no Hydra app runs and no run directory is created.

    Args:
        overrides: Hydra overrides as on the command line, e.g. `["robot=wheeled",
            "+variant=reliable", "agent.lr=1e-3"]`.

    Returns:
        The composed config (an OmegaConf `DictConfig` over the `TrainConfig` schema), ready for
        `train` or `validate`.

    Raises:
        hydra.errors.HydraException: An override names a group choice or key Hydra cannot compose.
    """
    from hydra import compose, initialize_config_dir

    register_configs()
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        return compose(config_name="train", overrides=free_form_as_adds(list(overrides)))


def run_seeds(cfg) -> list[int]:
    """The seeds a run trains: `seeds` if given, else n_seeds consecutive ones from `seed`, else [seed]."""
    if len(cfg.seeds):
        return [int(s) for s in cfg.seeds]
    if cfg.n_seeds:
        return [int(cfg.seed) + k for k in range(int(cfg.n_seeds))]
    return [int(cfg.seed)]


def _require(condition: bool, key: str, value: Any, expected: str) -> None:
    if not condition:
        raise ConfigError(f"{key}={value!r} is invalid: {expected}")


def unknown_keys(cfg: DictConfig, schema=TrainConfig, prefix: str = "") -> list[str]:
    """Keys of `cfg` that the schema does not have: the one check of unknown keys (Hydra adds a key
    given with `+key=value` even to a structured config, and the command line composes a plain
    unknown key that way too, so that it is refused here, once). Free-form values (FREE_FORM) take
    any key."""
    import dataclasses

    fields = {f.name: f for f in dataclasses.fields(schema)}
    unknown = []
    for key in cfg.keys():
        name = f"{prefix}{key}"
        if key not in fields:
            unknown.append(name)
            continue
        sub = fields[key].default_factory if fields[key].default_factory is not dataclasses.MISSING else None
        if sub is not None and dataclasses.is_dataclass(sub) and OmegaConf.is_dict(cfg[key]):
            unknown += unknown_keys(cfg[key], sub, f"{name}.")
    return unknown


#: what other libraries call a setting of this package (SB3, CleanRL, the zoo): the name here. An
#: unknown key whose last part is one of these is pointed to the package's key first, where spelling
#: alone would suggest a key of another meaning (agent.learning_rate is close to agent.learner).
ALIASES = {
    "learning_rate": "lr",
    "batch_size": "minibatch_size",
    "buffer_size": "memory_size",
    "replay_size": "memory_size",
    "learning_starts": "replay_start",
    "target_update_interval": "target_update",
    "target_network_frequency": "target_update",
    "target_update_freq": "target_update",
    "tau": "target_tau",
    "net_arch": "hidden",
    "hidden_sizes": "hidden",
    "exploration_initial_eps": "epsilon_start",
    "start_e": "epsilon_start",
    "exploration_final_eps": "epsilon_min",
    "end_e": "epsilon_min",
    "discount": "gamma",
    "n_steps": "n_step",
}

#: words of an unknown key that suggest a training budget (total_timesteps, n_iterations, ...)
BUDGET_WORDS = ("timestep", "steps", "iteration", "budget", "episode")


def _suggestion(unknown: str, keys: list[str], groups: list[str]) -> str | None:
    """The key an unknown one most likely meant: its alias (ALIASES) in the same group or anywhere,
    else a key of the same name in another group, else the closest spelling."""
    import difflib

    head, _, last = unknown.rpartition(".")
    alias = ALIASES.get(last)
    if alias is not None:
        same_group = f"{head}.{alias}" if head else alias
        if same_group in keys:
            return same_group
        elsewhere = [k for k in keys if k.rpartition(".")[2] == alias]
        if elsewhere:
            return elsewhere[0]
    same_name = [k for k in keys if k.rpartition(".")[2] == last and k != unknown]
    if same_name:  # lr for agent.lr, agent.seed for seed: the key under its own group (or each)
        return " or ".join(same_name)
    match = difflib.get_close_matches(unknown, keys + groups, n=1, cutoff=0.6)
    return match[0] if match else None


def _unknown_key_error(cfg: DictConfig, unknown: list[str]) -> ConfigError:
    first = unknown[0]
    value = OmegaConf.select(cfg, first)
    value = OmegaConf.to_container(value) if OmegaConf.is_config(value) else value
    keys = list(field_docs())
    groups = sorted({key.split(".")[0] for key in keys if "." in key})  # robot=, task=: a group's choice
    match = _suggestion(first, keys, groups)
    others = f"; unknown keys: {unknown}" if len(unknown) > 1 else ""
    last = first.rpartition(".")[2]
    budget = last not in ALIASES and any(word in last.lower() for word in BUDGET_WORDS)
    if budget and match not in ("agent.episodes", "agent.iterations_per_episode"):
        match = None  # the budget's own line says it; total_timesteps is not agent.n_step
    return ConfigError(
        f"{first}={value!r} is not a setting of this package"
        + (f"; did you mean {match}?" if match else "")
        + f"{others} (`python -m snake_dqn.train --help` lists every key"
        + ("; the training budget is agent.episodes x agent.iterations_per_episode" if budget else "")
        + ")"
    )


#: The jobs the command line's preflight validated, as fingerprints (`checked_fingerprint`) of their
#: config and folder: set by `python -m snake_dqn.train` for the processes that run them (a sweep's
#: workers inherit it), so that `train` validates each job once.
CHECKED_ENV = "SNAKE_DQN_CHECKED"


def checked_fingerprint(cfg: DictConfig, run_dir: str | Path) -> str:
    """The fingerprint of a job as validated: its config (without Hydra's node), its folder and
    the machine (validate also checks what the machine has: a GPU, MuJoCo)."""
    import hashlib
    import socket

    text = "\0".join(
        (OmegaConf.to_yaml(cfg, sort_keys=True), str(Path(run_dir).resolve()), socket.gethostname())
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def checked_by_preflight(cfg: DictConfig, run_dir: str | Path) -> bool:
    """Whether the command line's preflight validated this job already (CHECKED_ENV)."""
    listed = os.environ.get(CHECKED_ENV, "")
    return bool(listed) and checked_fingerprint(cfg, run_dir) in listed.split(",")


def validate(cfg: DictConfig | TrainConfig) -> None:
    """Check that a training config can train, before anything is created.

    Args:
        cfg: The config to check: a composed `DictConfig` or a `TrainConfig`.

    Raises:
        ConfigError: A key the schema does not have, a required setting left unset, or a value
            (or combination of values) that cannot train; the message names key and value.
    """
    if not isinstance(cfg, DictConfig):
        cfg = OmegaConf.structured(cfg)
    unknown = unknown_keys(cfg)
    if unknown:
        raise _unknown_key_error(cfg, unknown)
    for key in ("robot.name", "robot.t_interval", "robot.link_length", "task.name", "task.eval_duration"):
        _require(
            not OmegaConf.is_missing(cfg, key), key, "???", "must be set (choose robot=... and task=...)"
        )
    check_fields(cfg)
    _validate_agent(cfg.agent)
    _validate_latency(cfg.task, cfg.agent)
    _validate_start(cfg)
    _validate_run(cfg)
    _validate_with_env(cfg)


def check_fields(cfg, schema=TrainConfig, prefix: str = "") -> None:
    """Every field's own constraint (its `setting(check=...)`), once, on the composed config: the
    first that fails is a ConfigError naming the key and the value."""
    import dataclasses

    for f in dataclasses.fields(schema):
        if schema is TrainConfig and f.name in _NESTED:
            check_fields(cfg[f.name], _NESTED[f.name], f"{prefix}{f.name}.")
            continue
        check = f.metadata.get("check") or _choice_check(f.type)
        if check is None or OmegaConf.is_missing(cfg, f.name):
            continue
        node = cfg[f.name]
        value = OmegaConf.to_container(node) if OmegaConf.is_config(node) else node
        _require(check.holds(value), f"{prefix}{f.name}", value, check.expected)


def _choice_check(kind) -> Check | None:
    """An option's own constraint: one of its Enum's values (a composed config has it already; a
    config made another way, e.g. OmegaConf.create, may not)."""
    choice = globals().get(kind) if isinstance(kind, str) else kind
    if not (isinstance(choice, type) and issubclass(choice, Choice)):
        return None
    values = [m.value for m in choice]
    return Check(lambda v: str(v) in values, f"one of {values}")


def _validate_start(cfg) -> None:
    """agent.start=weakest scores the greedy policy from every lattice start: on the kinematic robot,
    without latency (the evaluation from every start is that one)."""
    if cfg.agent.start != "weakest":
        share = cfg.agent.weakest_start_share
        _require(share is None, "agent.weakest_start_share", share, "applies to agent.start=weakest only")
        return
    for key, value, plain in (
        ("robot.backend", cfg.robot.backend, "kinematic"),
        ("task.latency", cfg.task.latency, 0),
    ):
        _require(
            str(value) == str(plain),
            "agent.start",
            "weakest",
            f"it scores the policy from every lattice start of the kinematic robot without latency; "
            f"with {key}={value} use agent.start=random",
        )


def _validate_latency(t, a) -> None:
    """A whole number of actions >= 0, and not with the options that read the robot's state from
    the observation as if the action ran at once."""
    _require(
        not (a.heading_relabels and a.n_step > 1),
        "agent.heading_relabels",
        a.heading_relabels,
        "relabels single transitions: use it with agent.n_step=1",
    )
    choices = [int(k) for k in t.latency_choices]
    if choices:
        _require(
            max(choices) > 0,
            "task.latency_choices",
            choices,
            "needs a latency above 0 (without one, leave it empty: task.latency=0)",
        )
        _require(
            int(t.latency) in choices,
            "task.latency",
            int(t.latency),
            f"with task.latency_choices={choices} it is the evaluations' latency: one of them",
        )
    if t.latency or choices:
        key = "task.latency_choices" if choices else "task.latency"
        _require(
            not len(a.symmetry),
            "agent.symmetry",
            list(a.symmetry),
            f"maps undelayed transitions: not with {key}",
        )
        _require(
            not a.mask_null_actions or t.latency_aware,
            "agent.mask_null_actions",
            True,
            f"with {key} it needs task.latency_aware=true: the mask is of the joint state where the"
            " action runs, after the pending actions the observation carries",
        )


def _validate_agent(a) -> None:
    """What no single AgentConfig field can check alone (each field's own range: its `check`): sizes
    against each other, and the combinations that cannot work together (an option's values are its
    Enum's, refused as Hydra composes)."""
    _validate_sizes(a)
    _validate_rates(a)
    _validate_combinations(a)


def _validate_sizes(a) -> None:
    _require(
        a.minibatch_size <= a.memory_size,
        "agent.minibatch_size",
        a.minibatch_size,
        f"must not exceed agent.memory_size={a.memory_size}",
    )
    _require(
        a.replay_start <= a.memory_size,
        "agent.replay_start",
        a.replay_start,
        f"must not exceed agent.memory_size={a.memory_size}",
    )


def _validate_rates(a) -> None:
    _require(
        0 <= a.epsilon_min <= a.epsilon_start <= 1,
        "agent.epsilon_min",
        a.epsilon_min,
        f"need 0 <= epsilon_min <= epsilon_start={a.epsilon_start} <= 1",
    )


def _validate_combinations(a) -> None:
    _require(
        a.replacement or a.minibatch_size <= a.replay_start,
        "agent.minibatch_size",
        a.minibatch_size,
        f"sampling without replacement needs minibatch_size <= agent.replay_start={a.replay_start}",
    )
    _require(
        not (len(a.symmetry) and a.n_step > 1),
        "agent.symmetry",
        list(a.symmetry),
        "augmentation maps single transitions: use it with agent.n_step=1",
    )
    _require(
        len(set(a.symmetry)) == len(a.symmetry), "agent.symmetry", list(a.symmetry), "must not repeat a map"
    )
    _require(
        not a.network or a.engine == "torch",
        "agent.network",
        OmegaConf.to_container(a.network) if OmegaConf.is_config(a.network) else a.network,
        "a network of your own trains on the torch engine: add agent.engine=torch",
    )
    _validate_device(a)


def _validate_device(a) -> None:
    device = str(a.device)
    if device == "cpu":
        return
    _require(
        a.engine == "torch", "agent.device", device, "the fast engine runs on the CPU: add agent.engine=torch"
    )
    import torch

    _require(
        torch.cuda.is_available(),
        "agent.device",
        device,
        "torch sees no GPU here (torch.cuda.is_available() is False)",
    )


def _validate_run(cfg) -> None:
    """The seeds: `seeds` against `n_seeds`, each in range, none twice."""
    given = list(cfg.seeds)
    _require(
        not (given and cfg.n_seeds and cfg.n_seeds != len(given)),
        "seeds",
        given,
        f"conflicts with n_seeds={cfg.n_seeds} (an experiment may set it): give n_seeds={len(given)} "
        "too, or n_seeds=0",
    )
    seeds = run_seeds(cfg)
    _require(all(0 <= s < 2**32 for s in seeds), "seeds", seeds, "must lie in [0, 2**32)")
    _require(len(set(seeds)) == len(seeds), "seeds", seeds, "must be distinct")


def _validate_with_env(cfg) -> None:
    """What only the environment can check: its own arguments, the backend, the perturbation, and
    that each symmetry map holds for the robot."""
    r, a = cfg.robot, cfg.agent
    try:  # the environment checks its own arguments (action grid, robot parameters, ...)
        from ..envs import SnakeEnv

        env = SnakeEnv(**env_kwargs(cfg))
    except (TypeError, ValueError) as error:
        raise ConfigError(f"robot/task/agent settings rejected by the environment: {error}") from error
    _validate_backend(r)
    _validate_perturbation(r)
    _validate_network(a, env)
    _validate_learner(a, env)
    from ..envs.symmetry import check_symmetry

    for name in a.symmetry:
        why = check_symmetry(env, name)
        _require(
            why is None,
            "agent.symmetry",
            list(a.symmetry),
            f"{name!r} does not hold for robot {r.name}: {why}",
        )
    _require(
        not a.heading_relabels or env.observation_space.shape[0] > env.robot.n_joints,
        "agent.heading_relabels",
        a.heading_relabels,
        "the observation has no heading to relabel",
    )


def _validate_network(a, env) -> None:
    """A network of your own is built once for one seed and run on a probe batch."""
    if a.engine != "torch" or not a.network:
        return
    from ..dqn.torch_engine import NetworkError, build_q

    try:  # the input scale does not change a shape: the probe runs unscaled
        build_q(a, env.observation_space.shape[0], env.action_values, [0], None)
    except NetworkError as error:
        raise ConfigError(str(error)) from None


def _validate_learner(a, env) -> None:
    """A learner of your own (agent.learner) is built once, for one seed."""
    if not a.learner:
        return
    from ..dqn.learner import make_learner

    node = OmegaConf.to_container(a.learner) if OmegaConf.is_config(a.learner) else a.learner
    target = node.get("_target_") if isinstance(node, dict) else None
    try:
        make_learner(a, env.observation_space.shape[0], env.action_values, [0], None)
    except Exception as error:  # an import that fails, a bad argument, not a Learner
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        first = first.replace(", set env var HYDRA_FULL_ERROR=1 to see chained exception", "")
        raise ConfigError(f"agent.learner._target_={target!r} cannot be built: {first}") from None


def _validate_backend(r) -> None:
    if r.backend == "kinematic":  # an Enum: any other value is refused as Hydra composes
        return
    from ..physics.model import physics_params_class

    params = physics_params_class(r.name)
    physics = _plain(r.physics)
    known = sorted(params.__dataclass_fields__)
    for key, value in physics.items():
        _require(key in known, f"robot.physics.{key}", value, f"not a physics parameter (known: {known})")
    try:
        params(**physics)
    except (TypeError, ValueError) as error:
        raise ConfigError(f"robot.physics={physics!r} is invalid: {error}") from error
    try:
        import mujoco  # noqa: F401
    except ImportError:
        _require(False, "robot.backend", r.backend, "needs MuJoCo: pip install -e '.[physics]'")


def _validate_perturbation(r) -> None:
    from ..envs.perturb import check_ranges, make_perturbation, perturbed_kwargs

    try:
        perturbation = make_perturbation(_plain(r.perturbation))
        perturbation.check(float(r.t_interval))
        perturbed_kwargs({"robot": r.name, "robot_kwargs": {}}, perturbation)
        check_ranges(_plain(r.randomize), float(r.t_interval))
    except (TypeError, ValueError) as error:
        raise ConfigError(f"robot.{error}") from None


def perturbed(cfg) -> bool:
    """Whether a run trains on a perturbed or randomised robot (a config saved before these keys
    existed: no)."""
    return any(bool(OmegaConf.select(cfg, f"robot.{k}", default=None)) for k in ("perturbation", "randomize"))


def backend_kwargs(cfg) -> dict[str, Any]:
    """How a run's envs simulate the robot (make_backend_env's arguments)."""
    return {"backend": str(cfg.robot.backend), "physics": _plain(cfg.robot.physics)}


def _plain(node):
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node)


def env_kwargs(cfg) -> dict[str, Any]:
    """SnakeEnv arguments for a run's config."""
    return {
        "robot": cfg.robot.name,
        "robot_kwargs": {"link_length": cfg.robot.link_length, **_plain(cfg.robot.params)},
        "task": cfg.task.name,
        "t_interval": cfg.robot.t_interval,
        "a_max": cfg.agent.a_max,
        "a_interval": cfg.agent.a_interval,
        "c1": cfg.task.c1,
        "c2": cfg.task.c2,
        "c3": cfg.task.c3,
    }


if __name__ == "__main__":
    print(configuration_reference(), end="")
