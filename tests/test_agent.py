"""DQN's parts as switches: each option against a hand computation or torch, and the symmetry maps
against the env itself."""

import math
import re

import numpy as np
import pytest
import torch
from hydra_utils import compose_train

from snake_dqn.dqn import Adam, DQNAgent, FastQ, QNetwork, RMSprop, epsilon_at, kernels
from snake_dqn.dqn.agent import NStepBuffer, input_scale
from snake_dqn.dqn.replay import ReplayMemory, Transitions
from snake_dqn.envs import SnakeEnv, SnakeVectorEnv, action_grid
from snake_dqn.envs.symmetry import Augmenter, check_symmetry
from snake_dqn.run.config import ConfigError, validate
from snake_dqn.train import train

VALUES = torch.as_tensor(action_grid(2, math.pi / 8, math.pi / 8), dtype=torch.float32)


def agent_for(overrides, n_seeds=2):
    cfg = compose_train(overrides)
    agent_cfg = __import__("omegaconf").OmegaConf.to_object(cfg.agent)
    env = SnakeVectorEnv(n_seeds, max_episode_steps=None, robot="swimmer", robot_kwargs={"link_length": 4.0})
    return DQNAgent(agent_cfg, env, list(range(n_seeds))), env


def random_batch(rng, k=2, b=8):
    obs = rng.uniform(-1.5, 1.5, size=(k, b, 3)).astype(np.float32)
    return Transitions(
        obs,
        rng.integers(0, 8, size=(k, b)),
        rng.normal(size=(k, b)).astype(np.float32),
        rng.uniform(-1.5, 1.5, size=(k, b, 3)).astype(np.float32),
        np.full((k, b), 0.99, dtype=np.float32),
    )


def memory_of(batch: Transitions) -> tuple[ReplayMemory, np.ndarray]:
    """A memory holding exactly `batch` (K, B), and the index (K, B) that draws it back in order."""
    k, b = batch.actions.shape
    masks = None if batch.next_masks is None else batch.next_masks.shape[-1]
    memory = ReplayMemory(b, batch.observations.shape[-1], list(range(k)), masks)
    for j in range(b):
        next_masks = None if masks is None else batch.next_masks[:, j]
        fields = [np.asarray(v)[:, j] for v in batch[:5]]
        memory.add(*fields, next_masks=next_masks)
    return memory, np.tile(np.arange(b), (k, 1))


def targets(agent, batch: Transitions) -> np.ndarray:
    """The fast learner's TD targets of `batch` (the compiled kernel's, kernels.td_targets)."""
    return agent.learner.targets(*memory_of(batch))


def test_double_dqn_target_by_hand(rng):
    agent, _ = agent_for(["agent.double=true"])
    q, q_target = agent.learner.network, agent.learner.target_network
    with torch.no_grad():  # make the target network differ from the online one
        q_target.flat.mul_(-0.5)
    batch = random_batch(rng)
    target = targets(agent, batch)
    nxt = torch.as_tensor(batch.next_observations)
    with torch.no_grad():
        chosen = q.all_q_values(nxt).argmax(-1)
        value = q_target.all_q_values(nxt).gather(-1, chosen[..., None])[..., 0].numpy()
        plain = q_target.all_q_values(nxt).max(-1).values.numpy()
    np.testing.assert_allclose(target, batch.rewards + 0.99 * value, rtol=1e-5, atol=1e-5)
    assert not np.allclose(value, plain)  # the test would notice a plain max


@pytest.mark.parametrize("batch_size", [32, 64])
def test_the_fused_update_bootstraps_from_q_hat_at_the_online_argmax(rng, batch_size):
    # The compiled update (kernels.minibatch_update) gathers its minibatch from D itself and evaluates
    # Q-hat at the chosen action only: its y = td + Q against torch's forward pass of every action.
    overrides = ["agent.double=true", "agent.scale_inputs=true", f"agent.minibatch_size={batch_size}"]
    agent, _ = agent_for(overrides, n_seeds=32)
    q, q_target = agent.learner.network, agent.learner.target_network
    q_target.flat.mul_(-0.5).add_(0.01)
    batch = random_batch(rng, k=32, b=agent.memory.capacity)
    for j in range(agent.memory.capacity):
        agent.memory.add(*[np.asarray(v)[:, j] for v in batch[:4]], 0.99)
    saved = agent.memory.state_dict()
    index = agent.memory.indices(batch_size)  # the draws the update makes next
    agent.memory.load_state_dict(saved)

    def take(v):
        return np.take_along_axis(np.asarray(v), index.reshape(32, batch_size, *[1] * (v.ndim - 2)), 1)

    s2 = torch.as_tensor(take(batch.next_observations))
    with torch.no_grad():  # before the update changes Q
        chosen = q.all_q_values(s2).argmax(-1)
        value = q_target.all_q_values(s2).gather(-1, chosen[..., None])[..., 0].numpy()
    td, q = agent.update()
    np.testing.assert_allclose(td + q, take(batch.rewards) + 0.99 * value, rtol=1e-5, atol=1e-5)


def test_masked_agent_chooses_and_bootstraps_only_actions_that_move_the_joints(rng):
    agent, env = agent_for(["agent.mask_null_actions=true", "agent.double=true"], n_seeds=2)
    exact = np.array([[np.pi / 2, -np.pi / 2, 0.3], [0.0, np.pi / 2, -1.0]])
    corner = exact.astype(np.float32)
    allowed = agent.allowed(corner)
    env.reset(options={"alpha": exact[0, :2], "theta": 0.0})
    np.testing.assert_array_equal(allowed[0], env.action_masks()[0])
    assert 0 < allowed.sum(axis=1).min() < 8
    for epsilon in (1.0, 0.0):  # the random and the greedy choice
        chosen = np.stack([agent.act(corner, epsilon) for _ in range(50)])
        assert allowed[np.arange(2), chosen].all()
    # the target's max (and Double DQN's argmax) run over the allowed actions at s' only
    batch = random_batch(rng)
    batch = batch._replace(next_observations=np.broadcast_to(corner[:, None], (2, 8, 3)).copy())
    # forbid also the action the unmasked argmax would take, so that the check can tell the two apart
    plain_best = agent.online.all_q_values(batch.next_observations).argmax(-1)
    masks = np.broadcast_to(allowed[:, None], (2, 8, 8)) & (np.arange(8) != plain_best[..., None])
    with torch.no_grad():
        agent.learner.target_network.flat.mul_(-0.5)
    target = targets(agent, batch._replace(next_masks=masks))
    online = np.where(masks, agent.online.all_q_values(batch.next_observations), -np.inf)
    hat = agent.learner.target.all_q_values(batch.next_observations)
    value = np.take_along_axis(hat, online.argmax(-1)[..., None], -1)[..., 0]
    np.testing.assert_allclose(target, batch.rewards + 0.99 * value, rtol=1e-6)
    unmasked = targets(agent, batch)
    assert not np.allclose(unmasked, target)  # the test would notice an unmasked argmax


def test_learning_rate_decays_linearly_to_its_final_fraction(rng):
    agent, env = agent_for(
        ["agent.lr_final_fraction=0.25", "agent.episodes=1", "agent.iterations_per_episode=150"]
    )
    total = (150 - agent.cfg.replay_start + 1) * agent.cfg.updates_per_iteration
    for updates, expected in ((0, 1.0), (total // 2, 0.625), (total, 0.25), (10 * total, 0.25)):
        agent.updates = updates
        assert agent.learning_rate() == pytest.approx(agent.cfg.lr * expected, rel=1e-2 if updates else 1e-12)
    agent, env = agent_for(
        ["agent.lr_final_fraction=0", "agent.episodes=1", "agent.iterations_per_episode=150"]
    )
    for _ in range(agent.cfg.replay_start):
        agent.memory.add(*[np.asarray(v)[0] for v in random_batch(rng, b=2)[:4]], 0.99)
    agent.updates = total  # the last step: a learning rate of 0 leaves the weights as they are
    before = agent.online.flat.copy()
    agent.update()
    np.testing.assert_array_equal(agent.online.flat, before)
    agent.updates = 0
    agent.update()
    assert not np.array_equal(agent.online.flat, before)


def test_n_step_returns_against_the_written_out_sum():
    buffer = NStepBuffer(3, 0.9)
    obs = [np.full((2, 3), t, dtype=float) for t in range(6)]
    rewards = [np.array([1.0, 2.0]) * (t + 1) for t in range(5)]
    out = []
    for t in range(5):
        out += buffer.push(obs[t], np.array([t, t]), rewards[t], obs[t + 1])
    assert len(out) == 3  # starts 0, 1, 2
    o, a, ret, nxt, discount = out[0]
    np.testing.assert_array_equal(o, obs[0])
    np.testing.assert_array_equal(nxt, obs[3])
    np.testing.assert_allclose(ret, rewards[0] + 0.9 * rewards[1] + 0.81 * rewards[2])
    assert discount == pytest.approx(0.9**3)
    tail = buffer.flush()  # the episode ends: starts 3 and 4 with the returns that remain
    assert [len(tail), tail[0][4], tail[1][4]] == [2, pytest.approx(0.81), pytest.approx(0.9)]
    np.testing.assert_allclose(tail[0][2], rewards[3] + 0.9 * rewards[4])
    np.testing.assert_array_equal(tail[1][3], obs[5])


def test_huber_and_mse_gradients_match_autograd(rng):
    # The loss is written once on the fast engine, in the kernels: its gradient against autograd's.
    for loss, torch_loss in (
        ("huber", torch.nn.functional.smooth_l1_loss),
        ("mse", torch.nn.functional.mse_loss),
    ):
        agent, _ = agent_for([f"agent.loss={loss}"], n_seeds=1)
        learner, q = agent.learner, agent.learner.q
        batch = random_batch(rng, k=1)
        memory, index = memory_of(batch)
        y = rng.normal(scale=3, size=(1, 8)).astype(np.float32)
        td, q_values = np.empty((1, 8), np.float32), np.empty((1, 8), np.float32)
        kernels.target_update(*q.kernel_args, *q.grad_args, memory.observations, memory.actions, index,
                              q.state_scale, q.actions_scaled, y, loss == "huber", td, q_values)  # fmt: skip
        x = torch.as_tensor(q.state_action(batch.observations, batch.actions))
        prediction = learner.network(x)
        value = torch_loss(prediction, torch.as_tensor(y))
        value.backward()
        network = learner.network
        expected = torch.cat([p.grad.reshape(-1) for p in [*network.weights, *network.biases]])
        grad = q.split(q.grad)
        ours = np.concatenate([g.reshape(-1) for g in grad[0::2] + grad[1::2]])
        np.testing.assert_allclose(ours, expected.numpy(), rtol=1e-4, atol=1e-6)
        np.testing.assert_allclose(q_values, prediction.detach().numpy(), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(td, y - q_values, rtol=1e-6)


def test_adam_matches_torch_optim(rng):
    """In float32, the parameters' type in every run (the kernel the package compiles)."""
    p = rng.normal(size=50).astype(np.float32)
    ours, theirs = p.copy(), torch.tensor(p, requires_grad=True)
    adam = Adam(ours, lr=1e-2, eps=1e-8)
    reference = torch.optim.Adam([theirs], lr=1e-2, eps=1e-8)
    for _ in range(20):
        g = rng.normal(size=50).astype(np.float32)
        adam.step(g)
        theirs.grad = torch.tensor(g)
        reference.step()
    np.testing.assert_allclose(ours, theirs.detach().numpy(), rtol=1e-6, atol=1e-7)


def test_per_sample_update_is_one_torch_step_per_transition(rng):
    agent, _ = agent_for(["agent.update=per_sample"], n_seeds=1)
    network = agent.learner.network
    reference = QNetwork(3, VALUES, (50, 10), [0])
    reference.load_state_dict(network.state_dict())
    params = [*reference.weights, *reference.biases]
    optimizer = torch.optim.RMSprop(params, lr=2e-4, alpha=0.9, eps=1e-7)
    batch = random_batch(rng, k=1)
    for i in range(agent.memory.capacity):  # fill D with copies of this batch, then draw it back
        j = i % 8
        agent.memory.add(
            batch.observations[:, j], batch.actions[:, j], batch.rewards[:, j], batch.next_observations[:, j]
        )
    saved = agent.memory.state_dict()
    drawn = agent.memory.sample(8)
    with torch.no_grad():  # every step towards the targets of Q-hat (= Q) before the first
        next_q = reference.all_q_values(torch.as_tensor(drawn.next_observations)).max(-1).values
    target = drawn.rewards + drawn.discounts * next_q.numpy()
    state = {k: v.clone() for k, v in network.state_dict().items()}
    agent.memory.load_state_dict(saved)  # the update draws `drawn` again
    td, q_values = agent.update()
    reference.load_state_dict(state)
    x = torch.as_tensor(agent.online.state_action(drawn.observations, drawn.actions))
    for j in range(8):
        optimizer.zero_grad()
        loss = ((torch.as_tensor(target[:, j : j + 1]) - reference(x[:, j : j + 1])) ** 2).mean()
        loss.backward()
        optimizer.step()
    for ours, theirs in zip(network.parameters(), reference.parameters()):
        torch.testing.assert_close(ours.detach(), theirs.detach(), rtol=1e-4, atol=1e-6)
    with torch.no_grad():  # Q after the last step, as the harness logs it
        np.testing.assert_allclose(q_values, reference(x).numpy(), rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(td + q_values, target, rtol=1e-5, atol=1e-5)


def test_soft_target_update_and_epsilon_schedules():
    a, b = np.ones(4), np.zeros(4)
    online, target = type("N", (), {"flat": a})(), FastQ.__new__(FastQ)
    target.flat = b
    FastQ.copy_from(target, online, tau=0.25)
    np.testing.assert_allclose(b, 0.25)
    assert epsilon_at(0, 1.0, 0.99954, 0.1) == 1.0
    assert epsilon_at(1250, 1.0, 0.9, 0.1, "linear", 2500) == pytest.approx(0.55)
    assert epsilon_at(9999, 1.0, 0.9, 0.1, "linear", 2500) == pytest.approx(0.1)


def test_input_scaling_brings_inputs_to_the_unit_box_and_both_passes_agree():
    env = SnakeVectorEnv(1, robot="swimmer")
    scale = input_scale(env, math.pi / 8)
    np.testing.assert_allclose(scale, [2 / np.pi, 2 / np.pi, 1 / np.pi, 8 / np.pi, 8 / np.pi])
    net = QNetwork(3, VALUES, (50, 10), [0], input_scale=scale)
    obs = torch.tensor([[[np.pi / 2, -np.pi / 2, np.pi]]], dtype=torch.float32)
    np.testing.assert_allclose(
        FastQ(net).all_q_values(obs.numpy()), net.all_q_values(obs).detach().numpy(), rtol=1e-5, atol=1e-6
    )
    plain = QNetwork(3, VALUES, (50, 10), [0])
    plain.load_state_dict({**net.state_dict(), "input_scale": torch.ones(5)})
    scaled_obs = obs * torch.as_tensor(scale[:3], dtype=torch.float32)
    velocities = VALUES * float(scale[3])
    x = torch.cat([scaled_obs.expand(1, 8, 3), velocities[None]], dim=-1)
    torch.testing.assert_close(net.all_q_values(obs)[0, 0], plain(x)[0])


def test_input_scale_reads_the_envs_own_factors_and_refuses_an_env_without_them():
    env = SnakeVectorEnv(1, robot="wheeled")  # joint angles by their largest limit, theta by pi
    joints = 1 / np.abs(env.robot.joint_limits).max(axis=1)
    np.testing.assert_allclose(env.observation_scale, [*joints, 1 / np.pi])
    env.observation_scale = np.array([1.0, 2.0])
    np.testing.assert_allclose(input_scale(env, 0.5), [1.0, 2.0, 2.0, 2.0])
    bare = type("Bare", (), {"action_values": env.action_values})()
    with pytest.raises(ValueError, match="observation_scale"):
        input_scale(bare, 0.5)


def test_glorot_init_like_keras():
    net = QNetwork(3, VALUES, (15050,), [0], init="glorot")
    assert all(float(b.detach().abs().max()) == 0 for b in net.biases)
    bound = math.sqrt(6 / (5 + 15050))
    largest = float(net.weights[0].detach().abs().max())
    assert 0.9 * bound < largest <= bound


@pytest.mark.parametrize(
    "robot,maps", [("swimmer", ["time_reversal", "mirror"]), ("wheeled", ["time_reversal"])]
)
def test_every_augmented_transition_is_what_the_env_returns(robot, maps, rng):
    settings = {"robot": robot, "task": "rotate_left" if robot == "swimmer" else "forward", "t_interval": 1.0}
    vector = SnakeVectorEnv(16, max_episode_steps=None, **settings)
    augmenter = Augmenter(maps, vector, vector.reward_fn)
    single = SnakeEnv(**settings)
    obs, _ = vector.reset(seed=1)
    checked = 0
    for _ in range(8):
        actions = rng.integers(0, 8, size=16)
        next_obs, _, _, _, info = vector.step(actions)
        for o, a, r, o2, mask in augmenter.images(obs, actions, next_obs, info):
            for k in np.flatnonzero(mask):
                alpha, theta = o[k, :-1].astype(float), float(o[k, -1])
                limits = single.robot.joint_limits
                if np.any(alpha < limits[:, 0]) or np.any(alpha > limits[:, 1]):
                    continue
                single.reset(options={"alpha": alpha, "theta": theta})
                got, reward, _, _, _ = single.step(int(a[k]))
                np.testing.assert_allclose(got[:-1], o2[k, :-1], atol=2e-6)
                assert abs(np.angle(np.exp(1j * (got[-1] - o2[k, -1])))) < 2e-6
                assert reward == pytest.approx(r[k], abs=1e-4)
                checked += 1
        obs = next_obs
    assert checked > 60


def test_mirror_does_not_hold_for_the_wheeled_box_and_time_reversal_does():
    wheeled, swimmer = SnakeEnv(robot="wheeled", t_interval=2.0), SnakeEnv(robot="swimmer")
    assert "not symmetric" in check_symmetry(wheeled, "mirror")
    assert check_symmetry(wheeled, "time_reversal") is None
    assert check_symmetry(swimmer, "mirror") is None


@pytest.mark.parametrize(
    "override,key",
    [
        ("agent.update=sometimes", "agent.update"),
        ("agent.n_step=0", "agent.n_step"),
        ("agent.updates_per_iteration=-1", "agent.updates_per_iteration"),
        ("agent.optimizer=sgd", "agent.optimizer"),
        ("agent.loss=l1", "agent.loss"),
        ("agent.target_tau=0", "agent.target_tau"),
        ("agent.reward_scale=-2", "agent.reward_scale"),
        ("agent.start=somewhere", "agent.start"),
        ("agent.symmetry=[flip]", "agent.symmetry"),
        ("agent.epsilon_schedule=cosine", "agent.epsilon_schedule"),
    ],
)
def test_bad_option_values_name_key_and_value(override, key):
    from hydra.errors import ConfigCompositionException

    try:
        cfg = compose_train([override])
    except ConfigCompositionException as error:  # not a value of the option's Enum: refused as composed
        message = f"{error} {error.__cause__}"
    else:
        with pytest.raises(ConfigError) as refused:
            validate(cfg)
        message = str(refused.value)
    assert key in message and override.split("=")[1].strip("[]") in message


def test_a_symmetry_the_robot_does_not_have_is_refused_before_any_work():
    with pytest.raises(ConfigError, match=r"agent\.symmetry.*'mirror' does not hold for robot wheeled"):
        validate(compose_train(["robot=wheeled", "agent.symmetry=[mirror]"]))
    with pytest.raises(ConfigError, match="n_step=1"):
        validate(compose_train(["agent.symmetry=[time_reversal]", "agent.n_step=3"]))


def _short(extra):
    return [
        "agent.episodes=2",
        "agent.iterations_per_episode=60",
        "eval_every=60",
        "write_gait_figure=false",
        "task.eval_duration=40",
        *extra,
    ]


@pytest.mark.parametrize(
    "options",
    [
        ["agent.double=true", "agent.n_step=3", "agent.optimizer=adam", "agent.loss=huber"],
        ["agent.update=per_sample", "agent.symmetry=[time_reversal,mirror]", "agent.scale_inputs=true"],
        [
            "agent.mask_null_actions=true",
            "agent.double=true",
            "agent.symmetry=[time_reversal]",
            "agent.start=fixed",
            "agent.lr_final_fraction=0.1",
        ],
        [
            "agent.updates_per_iteration=3",
            "agent.target_tau=0.1",
            "agent.target_update=1",
            "agent.start=fixed",
        ],
        [
            "agent.replacement=false",
            "agent.reward_scale=0.1",
            "agent.epsilon_schedule=linear",
            "agent.init=glorot",
        ],
    ],
    ids=[
        "double-nstep-adam-huber",
        "per_sample-symmetry-scaled",
        "mask",
        "replay_ratio-polyak-fixed",
        "misc",
    ],
)
def test_seed_k_of_a_batch_equals_the_single_run_with_every_option(tmp_path, options):
    batch = train(compose_train(_short(["seeds=[4,5]", *options])), tmp_path / "batch")
    single = train(compose_train(_short(["seed=5", *options])), tmp_path / "single")
    np.testing.assert_allclose(batch[1]["episode_returns"], single[0]["episode_returns"], rtol=1e-4)
    for key in ("dx", "dtheta", "q_error"):
        assert batch[1]["eval"][key] == pytest.approx(single[0]["eval"][key], rel=1e-3, abs=1e-4)


def test_fixed_start_begins_every_episode_at_the_start_shape(tmp_path):
    metrics = train(compose_train(_short(["agent.start=fixed", "robot=wheeled"])), tmp_path)
    # Every episode from (-pi/4, pi/4), theta 0, so the two episodes' first transitions are the same.
    checkpoint = torch.load(tmp_path / "checkpoint.pt", weights_only=False)
    memory = checkpoint["agent"]["memory"]["observations"][0]
    np.testing.assert_allclose(memory[0].numpy(), [-np.pi / 4, np.pi / 4, 0.0], atol=1e-6)
    np.testing.assert_allclose(memory[60].numpy(), [-np.pi / 4, np.pi / 4, 0.0], atol=1e-6)
    assert metrics[0]["iterations"] == 120


def test_rmsprop_state_round_trip():
    p = np.zeros(3, np.float32)
    opt = RMSprop(p, 0.1, 0.9, 1e-7)
    opt.step(np.ones(3, np.float32))
    other = RMSprop(np.zeros(3, np.float32), 0.1, 0.9, 1e-7)
    other.load_state_dict(opt.state_dict())
    np.testing.assert_array_equal(other.square_avg, opt.square_avg)


@pytest.mark.parametrize(
    "override,key", [("+foo=1", "foo"), ("+iterations=1000", "iterations"), ("+agent.lrr=1e-3", "agent.lrr")]
)
def test_keys_outside_the_schema_are_refused_even_with_plus(override, key):
    with pytest.raises(ConfigError, match=rf"^{key.replace('.', chr(92) + '.')}=.*not a setting"):
        validate(compose_train([override]))


def test_a_negative_seed_names_the_key():
    with pytest.raises(ConfigError, match=r"seed=-1 is invalid"):
        validate(compose_train(["seed=-1"]))


@pytest.mark.parametrize("robot", ["swimmer", "wheeled"])
def test_a_heading_relabel_is_the_envs_own_step_from_the_rotated_pose(robot, rng):
    from snake_dqn.envs.symmetry import Augmenter, heading_shifts

    t_interval = 4.0 if robot == "swimmer" else 2.0
    kwargs = {"robot": robot, "task": "forward", "t_interval": t_interval}
    env = SnakeVectorEnv(4, max_episode_steps=None, **kwargs)
    augmenter = Augmenter([], env, env.reward_fn, reward_scale=0.1, headings=3)
    np.testing.assert_allclose(heading_shifts(3), [np.pi / 2, np.pi, 3 * np.pi / 2])
    obs, _ = env.reset(seed=5)
    for _ in range(6):  # a random walk: each step's relabels against the env stepped from the turned pose
        start_pose, start_alpha = env.pose.copy(), env.alpha.copy()
        actions = rng.integers(len(env.action_values), size=4)
        next_obs, _, _, _, info = env.step(actions)
        images = augmenter.images(obs, actions, next_obs, info)
        assert len(images) == 3
        for phi, (o, a, r, o2, mask) in zip(heading_shifts(3), images):
            turned = SnakeVectorEnv(4, max_episode_steps=None, **kwargs)
            turned.reset(seed=0)
            rotation = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
            turned.pose = np.column_stack(
                [start_pose[:, :2] @ rotation.T, np.angle(np.exp(1j * (start_pose[:, 2] + phi)))]
            )
            turned.alpha = start_alpha.copy()
            expected_obs = np.concatenate([turned.alpha, turned.pose[:, 2:]], axis=1).astype(np.float32)
            expected_next, expected_r, *_ = turned.step(actions)
            np.testing.assert_allclose(o, expected_obs, atol=1e-6)
            np.testing.assert_allclose(o2, expected_next, atol=1e-6)
            np.testing.assert_allclose(r, 0.1 * expected_r, atol=1e-9)
            assert mask.all() and (a == actions).all()
        obs = next_obs


def test_heading_relabels_fill_the_memory_and_bad_values_are_named():
    from snake_dqn.run.learner import build_agent

    cfg = compose_train(["robot=swimmer", "task=forward", "agent.heading_relabels=3"])
    validate(cfg)
    env = SnakeVectorEnv(2, max_episode_steps=None, robot="swimmer", task="forward", t_interval=4.0)
    agent = build_agent(__import__("omegaconf").OmegaConf.to_object(cfg.agent), env, [0, 1])
    obs, _ = env.reset(seed=0)
    next_obs, rewards, _, _, info = env.step(np.array([0, 5]))
    agent.observe(obs, np.array([0, 5]), rewards, next_obs, info)
    assert len(agent.memory) == 4  # the transition and its three relabels
    for override, message in [
        ("agent.heading_relabels=-1", "agent.heading_relabels=-1 is invalid: a whole number >= 0"),
        ("agent.n_step=3", "agent.heading_relabels=2 is invalid: relabels single transitions"),
    ]:
        with pytest.raises(ConfigError, match=re.escape(message)):
            validate(compose_train(["robot=swimmer", "task=forward", "agent.heading_relabels=2", override]))


def test_the_per_sample_update_is_one_compiled_kernel_for_every_seed_count(rng):
    """numba compiles a kernel per argument layout: the per-sample update's columns reach the same
    compiled target_update for one seed and for several (a second one costs 20-30 s on first use)."""
    from snake_dqn.dqn import kernels

    compiled = None
    for k in (1, 3):
        agent, _ = agent_for(["agent.update=per_sample"], n_seeds=k)
        batch = random_batch(rng, k=k)
        for i in range(agent.memory.capacity):
            j = i % 8
            agent.memory.add(
                batch.observations[:, j],
                batch.actions[:, j],
                batch.rewards[:, j],
                batch.next_observations[:, j],
            )
        agent.update()
        compiled = compiled or set(kernels.target_update.signatures)
        assert set(kernels.target_update.signatures) == compiled, k
