"""The torch engine (agent.engine=torch): autograd and torch.optim, checked against the fast engine
update for update, in lockstep over seeds, with networks of your own."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from hydra_utils import QUICK, compose_train
from omegaconf import OmegaConf

from snake_dqn.run.backends import make_backend_env
from snake_dqn.run.config import ConfigError, validate
from snake_dqn.run.learner import build_agent
from snake_dqn.train import train

OPTIONS = {
    "table1": [],
    "double": ["agent.double=true"],
    "n_step": ["agent.n_step=3"],
    "huber": ["agent.loss=huber"],
    "polyak": ["agent.target_tau=0.1"],
    "per_sample": ["agent.update=per_sample"],
    "updates_per_iteration": ["agent.updates_per_iteration=3"],
    "reward_scale": ["agent.reward_scale=0.1"],
    "scale_inputs": ["agent.scale_inputs=true"],
    "mask_null_actions": ["agent.mask_null_actions=true"],
    "symmetry": ["agent.symmetry=[time_reversal]"],
    "lr_decay": ["agent.lr_final_fraction=0.1", "agent.episodes=1", "agent.iterations_per_episode=80"],
    "memory_minibatch": ["agent.memory_size=60", "agent.minibatch_size=16", "agent.replacement=false"],
    "adam": ["agent.optimizer=adam", "agent.lr=0.001"],
    "reliable": ["+variant=reliable"],
    "three_hidden_layers": ["agent.hidden=[32,16,8]", "agent.double=true"],
    "one_hidden_layer": ["agent.hidden=[20]"],
}


def agents_on_the_same_data(overrides, robot="wheeled", seeds=(3, 4)):
    """The fast and the torch agent of one config, fed the same transitions (a random walk of the
    env), so that their memories hold and sample the same minibatches."""
    cfg = compose_train([f"robot={robot}", "task=forward", *overrides])
    validate(cfg)
    a = OmegaConf.to_object(cfg.agent)
    from snake_dqn.run.config import env_kwargs

    env = make_backend_env(len(seeds), **env_kwargs(cfg))
    fast = build_agent(a, env, list(seeds))
    a.engine = "torch"
    slow = build_agent(a, env, list(seeds))
    obs, _ = env.reset(seed=list(seeds))
    rng = np.random.default_rng(0)
    for _ in range(a.replay_start + 5):
        actions = rng.integers(len(env.action_values), size=len(seeds))
        next_obs, rewards, _, _, info = env.step(actions)
        for agent in (fast, slow):
            agent.observe(obs, actions, rewards, next_obs, info)
        obs = next_obs
    fast.end_episode(), slow.end_episode()
    return fast, slow


def parameters(agent) -> list[np.ndarray]:
    network = agent.learner.network
    return [p.detach().numpy().copy() for p in list(network.weights) + list(network.biases)]


@pytest.mark.parametrize("option", list(OPTIONS))
def test_one_update_is_the_same_on_both_engines(option):
    fast, slow = agents_on_the_same_data(OPTIONS[option])
    assert fast.engine == "fast" and slow.engine == "torch"
    before = parameters(fast)
    for got, want in zip(parameters(slow), before):
        np.testing.assert_array_equal(got, want)  # the same initial weights
    for _ in range(3):  # three updates: the optimizer's state (and a decaying lr) takes part
        td_fast, q_fast = fast.update()
        td_slow, q_slow = slow.update()
        fast.update_target(), slow.update_target()
    np.testing.assert_allclose(q_slow, q_fast, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(td_slow, td_fast, rtol=1e-5, atol=1e-5)
    for got, want, start in zip(parameters(slow), parameters(fast), before):
        step = np.abs(want - start).max()
        assert step > 0
        # the step each engine took agrees to 1e-6 of the parameters' scale
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(start).max()))
    targets = zip(
        fast.learner.target_network.state_dict().values(), slow.learner.target_network.state_dict().values()
    )
    for want, got in targets:
        np.testing.assert_allclose(got.numpy(), want.numpy(), rtol=1e-6, atol=1e-6)


def test_the_torch_update_is_autograd_and_torch_optim():
    _, slow = agents_on_the_same_data(["agent.loss=huber", "agent.lr_final_fraction=0.5"])
    learner = slow.learner
    assert isinstance(learner.optimizer, torch.optim.RMSprop)
    group = learner.optimizer.param_groups[0]
    assert (group["alpha"], group["eps"]) == (0.9, 1e-7)  # Keras' rho and epsilon
    slow.update()
    assert all(p.grad is not None for p in learner.network.parameters())  # loss.backward() filled them
    assert slow.learning_rate() < slow.cfg.lr == group["lr"]  # the first step at lr, then decayed
    slow.update()
    assert group["lr"] == pytest.approx(slow.cfg.lr * (1 - 0.5 / slow._total_updates), rel=1e-12)
    _, adam = agents_on_the_same_data(["agent.optimizer=adam"])
    assert isinstance(adam.learner.optimizer, torch.optim.Adam)


def test_seed_k_of_a_k_seed_torch_run_equals_its_one_seed_run(tmp_path):
    both = compose_train([*QUICK, "agent.engine=torch", "seeds=[0,1]"])
    alone = compose_train([*QUICK, "agent.engine=torch", "seed=1"])
    batch = train(both, tmp_path / "both")
    (single,) = train(alone, tmp_path / "alone")
    for key in ("dx", "dy", "dtheta"):
        assert batch[1]["eval"][key] == pytest.approx(single["eval"][key], abs=1e-4)
    np.testing.assert_allclose(batch[1]["episode_returns"], single["episode_returns"], rtol=1e-4)


@pytest.mark.parametrize(
    "target,per_action",
    [("snake_dqn.networks.layernorm_mlp", False), ("snake_dqn.networks.per_action_mlp", True)],
)
def test_a_network_of_your_own_trains_checkpoints_and_evaluates(tmp_path, target, per_action):
    from snake_dqn.run.evaluation import evaluate_run

    cfg = compose_train([*QUICK, "agent.engine=torch", "n_seeds=2", f"+agent.network={{_target_: {target}}}"])
    validate(cfg)
    metrics = train(cfg, tmp_path / "run")
    assert len(metrics) == 2 and metrics[0]["eval"] != metrics[1]["eval"]  # each seed its own weights
    assert all(np.isfinite(m["eval"]["q_error"]) for m in metrics)
    saved = json.loads((tmp_path / "run" / "seed_1" / "metrics.json").read_text())
    again = evaluate_run(tmp_path / "run", gait_figure=False)[1]
    assert again["dx"] == pytest.approx(saved["eval"]["dx"])  # the checkpoint rebuilds the network
    from snake_dqn.run.checkpoint import load_policy

    policy = load_policy(tmp_path / "run", seed=1)
    assert policy.q.per_action is per_action and policy(np.zeros(3, dtype=np.float32)) in range(8)


@pytest.mark.parametrize(
    "network,message",
    [
        ("{_target_: snake_dqn.networks.no_such_net}", "cannot be built"),
        ("{_target_: torch.zeros, _args_: [3]}", "cannot be built"),
        ("{_target_: builtins.dict}", "returned dict, not a torch.nn.Module"),
        ("{_target_: networks_for_tests.four_outputs}", "maps (3, 5) to (3, 4)"),
    ],
)
def test_a_bad_network_is_one_line_naming_the_key(network, message):
    cfg = compose_train(["agent.engine=torch", f"+agent.network={network}"])
    with pytest.raises(ConfigError, match="agent.network") as error:
        validate(cfg)
    assert message in str(error.value) and "\n" not in str(error.value)


def test_a_network_needs_the_torch_engine_and_a_resume_keeps_the_engine(tmp_path):
    cfg = compose_train(["+agent.network={_target_: snake_dqn.networks.layernorm_mlp}"])
    with pytest.raises(ConfigError, match="agent.engine=torch"):
        validate(cfg)
    from snake_dqn.run.resume import check_resume

    train(compose_train(QUICK), tmp_path / "fast")
    other = compose_train([*QUICK, "agent.engine=torch"])
    with pytest.raises(ConfigError, match="agent.engine='torch' is invalid on resume"):
        check_resume(other, tmp_path / "fast" / "checkpoint.pt", 200)


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["agent.device=tpu"], "agent.device='tpu' is invalid: one of ['cpu', 'cuda', 'cuda:N']"),
        (["agent.device=cuda"], "the fast engine runs on the CPU: add agent.engine=torch"),
    ],
)
def test_a_bad_device_is_one_line(overrides, message):
    with pytest.raises(ConfigError) as error:
        validate(compose_train(overrides))
    assert message in str(error.value)


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a GPU: the refusal does not apply")
def test_cuda_without_a_gpu_is_refused_by_name():
    with pytest.raises(ConfigError, match="agent.device='cuda' is invalid: torch sees no GPU here"):
        validate(compose_train(["agent.engine=torch", "agent.device=cuda"]))


def test_the_device_memory_draws_and_gathers_what_the_host_memory_does(monkeypatch):
    """DeviceReplayMemory (the torch engine's memory on agent.device) exercised on the CPU device:
    the same minibatches as the host memory, and so the same updates."""
    from snake_dqn.dqn import agent as agent_module
    from snake_dqn.dqn.replay import DeviceReplayMemory

    _, plain = agents_on_the_same_data(["agent.mask_null_actions=true", "+variant=reliable"])
    monkeypatch.setattr(  # what agent.device=cuda builds, on the CPU device
        agent_module,
        "ReplayMemory",
        lambda capacity, obs_dim, seeds, n: DeviceReplayMemory(capacity, obs_dim, seeds, n, "cpu"),
    )
    _, mirrored = agents_on_the_same_data(["agent.mask_null_actions=true", "+variant=reliable"])
    assert isinstance(mirrored.memory, DeviceReplayMemory)
    for name, tensor in mirrored.memory.tensors.items():
        assert torch.equal(mirrored.memory.mirror[name], tensor), name
    for _ in range(3):
        np.testing.assert_array_equal(plain.update()[1], mirrored.update()[1])
    for got, want in zip(parameters(mirrored), parameters(plain)):
        np.testing.assert_array_equal(got, want)


@pytest.mark.skipif(
    not torch.cuda.is_available(), reason="no GPU on this machine (torch.cuda.is_available())"
)
def test_the_torch_engine_trains_on_a_gpu(tmp_path):
    metrics = train(compose_train([*QUICK, "agent.engine=torch", "agent.device=cuda", "n_seeds=4"]), tmp_path)
    assert len(metrics) == 4 and all(np.isfinite(m["eval"]["q_error"]) for m in metrics)
