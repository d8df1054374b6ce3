"""A delay drawn per episode (task.latency_choices): each copy of the delayed env at its own latency,
checked against the exact single env; the draw a function of (seed, episode); seed k of a batch its
single run; resume exact; bad input named."""

import json
from pathlib import Path

import hydra_utils
import numpy as np
import pytest
from hydra_utils import compose_train

from snake_dqn.envs import SnakeVectorEnv
from snake_dqn.envs.delay import HOLD, DelayedVectorEnv
from snake_dqn.run.config import ConfigError, validate
from snake_dqn.run.starts import EpisodeLatencies, episode_latency

KWARGS = {"robot": "swimmer", "robot_kwargs": {"link_length": 4.0}, "task": "forward", "t_interval": 4.0}
CHOICES = [0, 1, 2]


def single(alpha, pose):
    """The exact env, one copy, placed at a joint state and pose."""
    env = SnakeVectorEnv(1, max_episode_steps=None, **KWARGS)
    env.reset(seed=0, options={"alpha": alpha, "theta": 0.0})
    env.pose, env.alpha = pose[None].copy(), alpha[None].copy()
    return env


def test_each_copy_runs_the_action_chosen_its_own_k_steps_earlier_in_every_episode(rng):
    """Four seeds, five episodes each at the latency drawn for (seed, episode): every step of every
    copy against the exact single env run with the action chosen k steps before (or held still)."""
    seeds = [0, 1, 2, 3]
    draws = EpisodeLatencies(CHOICES, seeds)
    env = DelayedVectorEnv(SnakeVectorEnv(4, max_episode_steps=None, **KWARGS), 0, True, max_latency=2)
    n_actions = len(env.action_values)
    seen = set()
    for episode in range(5):
        options = draws(episode)
        ks = options["latency"]
        assert ks.tolist() == [episode_latency(s, episode, CHOICES) for s in seeds]
        obs, _ = env.reset(seed=seeds if episode == 0 else None, options=options)
        exact = [single(env.alpha[k].copy(), env.pose[k].copy()) for k in range(4)]
        chosen = []
        for t in range(6):
            actions = rng.integers(n_actions, size=4)
            chosen.append(actions)
            obs, reward, _, _, info = env.step(actions)
            for k, lag in enumerate(ks):
                seen.add(int(lag))
                if t < lag:  # nothing chosen lag steps before: the joints hold still
                    assert info["executed"][k] == HOLD and info["dx"][k] == 0.0
                    before = exact[k].alpha.copy()
                    np.testing.assert_array_equal(env.alpha[k], before[0])
                    continue
                assert info["executed"][k] == chosen[t - lag][k]
                plain_obs, plain_reward, *_ = exact[k].step(np.array([chosen[t - lag][k]]))
                np.testing.assert_array_equal(obs[k, :3], plain_obs[0])
                assert reward[k] == plain_reward[0]
                # then the pending actions' velocities, slot j the one that runs j steps after the
                # next (zeros past the copy's latency), then the copy's latency
                pending = [env.action_values[chosen[t - j][k]] for j in range(lag - 1, -1, -1)]
                expected = np.concatenate([*pending, np.zeros(2 * (2 - lag)), [lag]]).astype(np.float32)
                np.testing.assert_allclose(obs[k, 3:], expected)
    assert seen == set(CHOICES)  # every latency of the choices was drawn and checked


def test_a_fixed_latency_is_the_varied_env_at_that_latency_in_its_own_slots():
    fixed = DelayedVectorEnv(SnakeVectorEnv(2, max_episode_steps=None, **KWARGS), 2)
    varied = DelayedVectorEnv(SnakeVectorEnv(2, max_episode_steps=None, **KWARGS), 2, True, max_latency=2)
    a, b = fixed.reset(seed=[5, 6])[0], varied.reset(seed=[5, 6])[0]
    for actions in ([3, 4], [1, 7], [0, 2], [6, 6]):
        a, ra, *_ = fixed.step(np.array(actions))
        b, rb, *_ = varied.step(np.array(actions))
        np.testing.assert_array_equal(a, b[:, :-1])  # the same, and the latency after it
        np.testing.assert_array_equal(b[:, -1], 2.0)
        np.testing.assert_array_equal(ra, rb)


def test_the_env_state_carries_each_copys_latency_mid_episode(rng):
    def fresh():
        return DelayedVectorEnv(SnakeVectorEnv(3, max_episode_steps=None, **KWARGS), 0, True, max_latency=2)

    env = fresh()
    env.reset(seed=[0, 1, 2], options={"latency": np.array([2, 0, 1])})
    for _ in range(3):
        env.step(rng.integers(8, size=3))
    state, actions = env.get_state(), rng.integers(8, size=(4, 3))
    restored = fresh()  # latency 0 everywhere until the state says otherwise
    restored.set_state(state)
    for a in actions:
        one, *_ = env.step(a)
        two, *_ = restored.step(a)
        np.testing.assert_array_equal(one, two)
    assert restored.latencies.tolist() == [2, 0, 1]


def test_a_bad_latency_at_a_reset_is_named():
    env = DelayedVectorEnv(SnakeVectorEnv(2, **KWARGS), 0, True, max_latency=2)
    with pytest.raises(ValueError, match=r"latency=\[0, 3\] is invalid: whole numbers in \[0, 2\]"):
        env.reset(options={"latency": np.array([0, 3])})
    with pytest.raises(ValueError, match="needs a DelayedVectorEnv with max_latency"):
        DelayedVectorEnv(SnakeVectorEnv(2, **KWARGS), 1).reset(options={"latency": 1})


def test_the_draw_is_a_function_of_seed_and_episode_alone():
    draws = [episode_latency(7, e, CHOICES) for e in range(40)]
    assert draws == [episode_latency(7, e, CHOICES) for e in range(40)]
    assert set(draws) == set(CHOICES)  # uniform over the choices: each one drawn in 40
    merged = EpisodeLatencies(CHOICES, [7, 8], {"alpha": np.zeros(2)})(3)
    assert set(merged) == {"alpha", "latency"} and merged["latency"].tolist() == [
        episode_latency(7, 3, CHOICES),
        episode_latency(8, 3, CHOICES),
    ]


#: hydra_utils.QUICK on the reliable swimmer with a delay drawn per episode (the callers set the episodes)
QUICK = [
    "robot=swimmer",
    "task=forward",
    "+variant=reliable",
    "task.latency_choices=[0,1,2]",
    "agent.iterations_per_episode=50",
    "agent.replay_start=20",
    *(o for o in hydra_utils.QUICK if not o.startswith(("agent.episodes=", "agent.iterations_per_episode="))),
]


def metrics(run: Path, seed: int) -> dict:
    return json.loads((run / f"seed_{seed}" / "metrics.json").read_text())


def test_a_run_over_drawn_latencies_keeps_seed_k_equal_to_its_single_run_and_resumes_exactly(tmp_path):
    from snake_dqn.train import train

    both = train(compose_train([*QUICK, "agent.episodes=4", "seeds=[3,4]"]), tmp_path / "both")
    one = train(compose_train([*QUICK, "agent.episodes=4", "seed=4"]), tmp_path / "one")
    for key in ("episode_returns", "eval_history", "eval"):  # as text: q_error is NaN under a latency
        assert json.dumps(both[1][key]) == json.dumps(one[0][key])
    for k, seed in enumerate((3, 4)):
        assert both[k]["episode_latencies"] == [episode_latency(seed, e, CHOICES) for e in range(4)]
    assert len(set(both[0]["episode_latencies"] + both[1]["episode_latencies"])) > 1  # latencies vary
    # the final evaluation also scores each latency of the choices from the start shape
    assert set(both[0]["eval"]["fraction_by_latency"]) == {"0", "1", "2"}
    assert both[0]["eval"]["fraction_by_latency"]["0"] == both[0]["eval"]["fraction_of_optimal"]
    assert both[0]["eval"]["fraction_all_starts_min"] is not None  # at task.latency 0: every start
    from snake_dqn.run.checkpoint import load_policy

    assert (
        load_policy(tmp_path / "one").n_obs == 3 + 2 * 2 + 1
    )  # joints and theta, 2 pending slots, the latency
    # resume: 2 episodes, then continued to 4, as the uninterrupted run
    train(compose_train([*QUICK, "agent.episodes=2", "seeds=[3,4]"]), tmp_path / "resumed")
    train(compose_train([*QUICK, "agent.episodes=4", "seeds=[3,4]", "resume=true"]), tmp_path / "resumed")
    for seed in (3, 4):
        again, whole = metrics(tmp_path / "resumed", seed), metrics(tmp_path / "both", seed)
        for key in ("eval", "eval_history", "episode_returns", "episode_latencies"):
            assert json.dumps(again[key]) == json.dumps(whole[key])


@pytest.mark.parametrize(
    "overrides,message",
    [
        (
            ["task.latency_choices=[0,1,1]"],
            "task.latency_choices=[0, 1, 1] is invalid: distinct whole numbers",
        ),
        (["task.latency_choices=[-1,1]"], "task.latency_choices=[-1, 1] is invalid: distinct whole numbers"),
        (["task.latency_choices=[0]"], "task.latency_choices=[0] is invalid: needs a latency above 0"),
        (
            ["task.latency_choices=[0,1,2]", "task.latency=3"],
            "task.latency=3 is invalid: with task.latency_choices=[0, 1, 2] it is the evaluations' latency",
        ),
        (
            ["task.latency_choices=[1,2]"],
            "task.latency=0 is invalid: with task.latency_choices=[1, 2] it is the evaluations' latency",
        ),
        (
            ["task.latency_choices=[0,2]", "task.latency_aware=false", "agent.mask_null_actions=true"],
            "agent.mask_null_actions=True is invalid: with task.latency_choices it needs "
            "task.latency_aware=true",
        ),
        (
            ["task.latency_choices=[0,2]", "agent.symmetry=[time_reversal]"],
            "agent.symmetry=['time_reversal'] is invalid: maps undelayed transitions: not with "
            "task.latency_choices",
        ),
    ],
)
def test_bad_latency_choices_name_key_and_value(overrides, message):
    with pytest.raises(ConfigError) as error:
        validate(compose_train(["robot=swimmer", "task=forward", *overrides]))
    assert message in str(error.value) and "\n" not in str(error.value)


@pytest.mark.parametrize("job", ["wheeled-rotate_right", "swimmer-forward"])
def test_the_named_configuration_composes_after_a_ready_job(job):
    cfg = compose_train([f"+ready={job}", "+latency=aware_k012"])
    validate(cfg)
    assert list(cfg.task.latency_choices) == CHOICES and cfg.tag == "aware_k012"
    assert cfg.agent.heading_relabels == 7 and not cfg.agent.symmetry and cfg.agent.mask_null_actions
    with pytest.raises(ConfigError, match="agent.symmetry=\\['time_reversal'\\] is invalid"):
        validate(compose_train(["+latency=aware_k012", f"+ready={job}"]))  # before the job: its own win
