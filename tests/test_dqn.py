"""DQN parts of Algorithm 1: replay memory, Q-network, epsilon schedule, and the configuration."""

import math

import numpy as np
import pytest
import torch
from hydra_utils import compose_train

from snake_dqn.dqn import FastQ, QNetwork, ReplayMemory, RMSprop, epsilon_at
from snake_dqn.envs import action_grid
from snake_dqn.run.config import ConfigError, validate


def test_replay_memory_is_a_ring_and_samples_what_is_stored():
    memory = ReplayMemory(capacity=5, obs_dim=3, seeds=[0, 1])
    for step in range(8):
        obs = np.full((2, 3), step, dtype=float)
        memory.add(obs, [step, step], [step * 1.0, -step * 1.0], obs + 1)
    assert len(memory) == 5 and memory.position.tolist() == [3, 3]
    assert sorted(memory.actions[0].tolist()) == [3, 4, 5, 6, 7]  # the oldest three were overwritten
    batch = memory.sample(64)
    assert batch.observations.shape == (2, 64, 3) and batch.actions.shape == (2, 64)
    assert set(batch.actions[0].tolist()) <= {3, 4, 5, 6, 7}
    np.testing.assert_array_equal(batch.rewards[1], -batch.actions[1])
    np.testing.assert_array_equal(batch.next_observations, batch.observations + 1)


def test_replay_memory_state_dict_round_trip_continues_the_same_samples():
    a = ReplayMemory(10, 2, seeds=[3])
    for step in range(7):
        a.add(np.full((1, 2), step), [step % 8], [0.5 * step], np.full((1, 2), step + 1))
    a.sample(4)
    b = ReplayMemory(10, 2, seeds=[99])
    b.load_state_dict(a.state_dict())
    np.testing.assert_array_equal(a.sample(8).actions, b.sample(8).actions)
    with pytest.raises(ValueError, match="shape"):
        ReplayMemory(11, 2, seeds=[3]).load_state_dict(a.state_dict())


def test_replay_memory_seed_k_of_many_equals_a_single_seed_memory():
    many, single = ReplayMemory(20, 2, seeds=[5, 6, 7]), ReplayMemory(20, 2, seeds=[6])
    for step in range(20):
        obs = np.random.default_rng(step).normal(size=(3, 2))
        many.add(obs, [1, 2, 3], [0.0, 1.0, 2.0], obs)
        single.add(obs[1:2], [2], [1.0], obs[1:2])
    np.testing.assert_array_equal(many.sample(8).observations[1], single.sample(8).observations[0])


def test_replay_draws_come_in_blocks_and_cover_the_memory_uniformly():
    # Each seed draws BLOCK uniforms at a time; index = floor(u * size), never size itself. Across a
    # block's end the draws go on from the seed's own generator, whatever the other seeds hold.
    many, single = ReplayMemory(1000, 1, seeds=[1, 2]), ReplayMemory(1000, 1, seeds=[2])
    for step in range(1000):
        obs = np.full((2, 1), step)
        many.add(obs, [0, 0], [0.0, 0.0], obs, mask=[step < 7, True])
        single.add(obs[1:], [0], [0.0], obs[1:])
    assert many.size.tolist() == [7, 1000]
    draws = np.concatenate([many.indices(32) for _ in range(3 * ReplayMemory.BLOCK // 32 + 5)], axis=1)
    alone = np.concatenate([single.indices(32) for _ in range(3 * ReplayMemory.BLOCK // 32 + 5)], axis=1)
    np.testing.assert_array_equal(draws[1], alone[0])
    assert draws[0].min() == 0 and draws[0].max() == 6  # seed 0 has 7 transitions: all of them, no more
    counts = np.bincount(draws[1], minlength=1000)
    assert counts.max() < 40 and (counts > 0).mean() > 0.99  # about 12.5 each, over 12,448 draws


def test_q_network_shapes_and_all_actions_in_one_evaluation():
    values = torch.as_tensor(action_grid(2, math.pi / 8, math.pi / 8), dtype=torch.float32)
    net = QNetwork(3, values, (50, 10), seeds=[0, 1])
    assert [tuple(w.shape) for w in net.weights] == [(2, 5, 50), (2, 50, 10), (2, 10, 1)]
    obs = torch.randn(2, 4, 3)
    all_q = net.all_q_values(obs)
    assert all_q.shape == (2, 4, 8)
    for a in range(8):
        torch.testing.assert_close(all_q[:, :, a], net.q_value(obs, torch.full((2, 4), a)))


def test_q_network_seed_slice_equals_single_seed_network_and_linear_init():
    values = torch.as_tensor(action_grid(2, math.pi / 8, math.pi / 8), dtype=torch.float32)
    many, single = QNetwork(3, values, (50, 10), seeds=[4, 9]), QNetwork(3, values, (50, 10), seeds=[9])
    for w_many, w_single in zip(many.weights, single.weights):
        torch.testing.assert_close(w_many[1], w_single[0])
    assert not torch.equal(many.weights[0][0], many.weights[0][1])
    assert many.weights[0].abs().max() <= 1 / math.sqrt(5)
    obs = torch.randn(1, 6, 3)
    torch.testing.assert_close(many.all_q_values(obs.expand(2, 6, 3))[1], single.all_q_values(obs)[0])


def paper_network(seeds, hidden=(50, 10)):
    values = torch.as_tensor(action_grid(2, math.pi / 8, math.pi / 8), dtype=torch.float32)
    return QNetwork(3, values, hidden, seeds=seeds)


def test_hand_written_forward_and_backward_match_autograd():
    net = paper_network([0, 1, 2], hidden=(50, 10, 7))
    fast = FastQ(net)
    x = torch.randn(3, 16, 5, generator=torch.Generator().manual_seed(0))
    weights = torch.randn(3, 16, generator=torch.Generator().manual_seed(1))
    q = net(x)
    (q * weights).sum().backward()
    q_fast, inputs = fast.forward(x.numpy())
    np.testing.assert_allclose(q_fast, q.detach().numpy(), rtol=1e-5, atol=1e-6)
    grads = fast.split(fast.backward(inputs, weights.numpy()))
    autograd = [p.grad.numpy() for layer in zip(net.weights, net.biases) for p in layer]
    assert [g.shape for g in grads] == [g.shape for g in autograd]
    for mine, theirs in zip(grads, autograd):
        np.testing.assert_allclose(mine, theirs, rtol=1e-5, atol=1e-6)
    obs = x[:, :4, :3].numpy()
    np.testing.assert_allclose(
        fast.all_q_values(obs), net.all_q_values(torch.as_tensor(obs)).detach().numpy(), rtol=1e-5, atol=1e-6
    )


def test_numpy_views_share_the_torch_parameters():
    net = paper_network([0])
    fast = FastQ(net)
    fast.weights[0][0, 0, 0] = 123.0
    assert net.weights[0][0, 0, 0].item() == 123.0
    fast.flat[-1] = -7.0  # the flat buffer is the last layer's bias at its end
    assert net.biases[-1].flatten()[-1].item() == -7.0
    net.load_state_dict(paper_network([5]).state_dict())  # loading keeps the shared memory
    np.testing.assert_array_equal(fast.weights[0], net.weights[0].detach().numpy())


def test_hand_written_rmsprop_matches_torch():
    reference, mine = paper_network([4, 5]), paper_network([4, 5])
    torch_opt = torch.optim.RMSprop(reference.parameters(), lr=2e-4, alpha=0.9, eps=1e-7)
    fast = FastQ(mine)
    opt = RMSprop(fast.flat, lr=2e-4, alpha=0.9, eps=1e-7)
    generator = torch.Generator().manual_seed(2)
    for _ in range(50):
        x = torch.randn(2, 8, 5, generator=generator)
        y = torch.randn(2, 8, generator=generator)
        torch_opt.zero_grad()
        ((y - reference(x)) ** 2).mean(dim=1).sum().backward()
        torch_opt.step()
        q, inputs = fast.forward(x.numpy())
        opt.step(fast.backward(inputs, -2.0 * (y.numpy() - q) / 8))
    for a, b in zip(reference.parameters(), mine.parameters()):
        np.testing.assert_allclose(a.detach().numpy(), b.detach().numpy(), rtol=1e-4, atol=1e-6)
    assert not torch.equal(reference.weights[0], paper_network([4, 5]).weights[0])  # it did train
    restored = RMSprop(fast.flat.copy(), lr=2e-4, alpha=0.9, eps=1e-7)
    restored.load_state_dict(opt.state_dict())
    np.testing.assert_array_equal(restored.square_avg, opt.square_avg)


def test_epsilon_schedule():
    assert epsilon_at(0, 1.0, 0.99954, 0.1) == 1.0
    assert epsilon_at(100, 1.0, 0.99954, 0.1) == pytest.approx(0.99954**100)
    assert epsilon_at(5000, 1.0, 0.99954, 0.1) == pytest.approx(0.1, abs=1e-3)  # REFERENCE.md §4
    assert epsilon_at(20000, 1.0, 0.99954, 0.1) == 0.1


def test_defaults_are_table_1():
    cfg = compose_train(["robot=wheeled", "task=forward"])
    a = cfg.agent
    table1 = {
        "memory_size": 250,
        "episodes": 10,
        "iterations_per_episode": 500,
        "epsilon_start": 1.0,
        "epsilon_decay": 0.99954,
        "replay_start": 50,
        "minibatch_size": 8,
        "gamma": 0.99,
        "target_update": 20,
        "lr": 0.0002,
    }
    assert {key: a[key] for key in table1} == table1
    assert a.a_max == pytest.approx(math.pi / 8) and a.a_interval == pytest.approx(math.pi / 8)
    assert (cfg.task.c1, cfg.task.c2, cfg.task.c3) == (10.0, 10.0, 1.0)
    assert list(a.hidden) == [50, 10]
    assert cfg.robot.t_interval == 2.0 and compose_train(["robot=swimmer"]).robot.t_interval == 4.0
    assert compose_train(["task=rotate_left"]).task.eval_duration == 400.0
    assert cfg.task.eval_duration == 200.0
    validate(cfg)


@pytest.mark.parametrize(
    "override,key",
    [
        ("agent.lr=0", "agent.lr"),
        ("agent.lr=-0.1", "agent.lr"),
        ("agent.minibatch_size=300", "agent.minibatch_size"),
        ("agent.replay_start=251", "agent.replay_start"),
        ("agent.gamma=0", "agent.gamma"),
        ("agent.gamma=1.5", "agent.gamma"),
        ("agent.gamma=1", "agent.gamma"),  # the yardstick's discounted MDP needs gamma < 1
        ("robot.name=hexapod", "robot.name"),
        ("task.name=sideways", "task.name"),
        ("robot.t_interval=-2", "robot.t_interval"),
        ("agent.a_interval=0.3", "a_interval"),
        ("seeds=[1,1]", "seeds"),
    ],
)
def test_bad_values_name_the_key_and_the_value(override, key):
    cfg = compose_train([override])
    value = override.split("=", 1)[1]
    with pytest.raises(ConfigError, match=key) as error:
        validate(cfg)
    assert value.strip("[]").split(",")[0] in str(error.value)


def test_the_torch_path_of_wide_layers_equals_the_numpy_path(monkeypatch):
    values = torch.as_tensor(action_grid(2, math.pi / 8, math.pi / 8), dtype=torch.float32)
    net = QNetwork(3, values, (1500,), seeds=[0, 1])
    wide = FastQ(net)
    monkeypatch.setattr(FastQ, "WIDE", 10**9)
    narrow = FastQ(net)
    assert wide._wide and not narrow._wide
    x = np.random.default_rng(0).uniform(-1, 1, size=(2, 16, 5)).astype(np.float32)
    (q_wide, inputs_wide), (q_narrow, inputs_narrow) = wide.forward(x), narrow.forward(x)
    np.testing.assert_allclose(q_wide, q_narrow, rtol=1e-5, atol=1e-5)
    d = np.random.default_rng(1).normal(size=(2, 16)).astype(np.float32)
    np.testing.assert_allclose(
        wide.backward(inputs_wide, d), narrow.backward(inputs_narrow, d), rtol=1e-4, atol=1e-4
    )
    # Without a backward pass the wide layer is taken in blocks (BLOCK units, the last one shorter).
    q_blocked, kept = wide.forward(x, keep=False)
    assert kept == [] and 1500 % FastQ.BLOCK != 0
    np.testing.assert_allclose(q_blocked, q_narrow, rtol=1e-5, atol=1e-5)
    obs = x[:, :4, :3]
    np.testing.assert_allclose(wide.all_q_values(obs), narrow.all_q_values(obs), rtol=1e-5, atol=1e-5)


def test_reused_buffers_never_change_a_returned_value_or_the_numbers():
    """Layers write into buffers kept per shape: values handed out stay put, and the result is the
    plain formula's to the bit (the same exactly rounded operations)."""
    values = torch.as_tensor(action_grid(2, math.pi / 8, math.pi / 8), dtype=torch.float32)
    net = QNetwork(3, values, (50, 10), seeds=[0, 1], input_scale=np.linspace(0.5, 2.0, 5))
    fast = FastQ(net)
    rng = np.random.default_rng(3)
    x1, x2 = (rng.uniform(-1, 1, size=(2, 7, 5)).astype(np.float32) for _ in range(2))
    q1, _ = fast.forward(x1)
    before = q1.copy()
    fast.forward(x2)
    np.testing.assert_array_equal(q1, before)
    h = x1
    for i, (w, b) in enumerate(zip(fast.weights, fast.biases)):
        h = h @ w + b
        h = np.maximum(h, 0.0) if i < len(fast.weights) - 1 else h
    np.testing.assert_array_equal(before, h[..., 0])
    obs = rng.uniform(-1, 1, size=(2, 4, 3)).astype(np.float32)
    first = fast.all_q_values(obs)
    fast.all_q_values(rng.uniform(-1, 1, size=(2, 4, 3)).astype(np.float32))
    np.testing.assert_array_equal(fast.all_q_values(obs), first)
    np.testing.assert_allclose(
        first, net.all_q_values(torch.from_numpy(obs)).detach().numpy(), rtol=1e-5, atol=1e-6
    )
