"""The registered env's fast step (floats around the remembered exact step) against the computation
it replaces: StepMemo.step composed with numpy, RewardConfig and np.append for the observation.
Equality and behaviour only; the timing lives in experiments/bench.py."""

import gymnasium as gym
import numpy as np
import pytest

import snake_dqn  # noqa: F401  (registers the environments)
from snake_dqn.envs import TASKS, RewardConfig, SnakeEnv, SnakeVectorEnv
from snake_dqn.envs.vector_env import JointStateTable
from snake_dqn.robots import StepMemo, WheeledSnake

#: the brief of the fast path: today's numbers to 1e-12 (on this platform they agree to the bit,
#: which tests/test_envs.py asks for the pose and joint angles)
ATOL = 1e-12


def old_step(env: SnakeEnv, memo: StepMemo, pose, alpha, theta_unwrapped, time, action):
    """SnakeEnv.step as it was (060f4f3): the memo's composed step, the batched RewardConfig."""
    r = memo.step(pose[None], alpha[None], env.action_values[action][None], np.array([env.t_interval]))
    new_pose, new_alpha = r.pose[0], r.alpha[0]
    dx, dtheta = new_pose[0] - pose[0], float(r.dtheta[0])
    reward = float(env.reward_fn(dx, dtheta, new_pose[2]))
    obs = (np.append(new_alpha, new_pose[2]) if env.observe_theta else new_alpha).astype(np.float32)
    info = {
        "x": float(new_pose[0]),
        "y": float(new_pose[1]),
        "theta": float(new_pose[2]),
        "theta_unwrapped": float(theta_unwrapped + dtheta),
        "dx": float(dx),
        "dtheta": dtheta,
        "rejected": bool(r.rejected[0]),
        "at_limit": np.array(r.at_limit[0], dtype=bool),
        "time": time + env.t_interval,
    }
    return new_pose, new_alpha, obs, reward, info


def assert_same_step(got, expected):
    (obs, reward, terminated, truncated, info), (_, alpha, exp_obs, exp_reward, exp_info) = got, expected
    assert not terminated and not truncated
    assert obs.dtype == np.float32 and obs.shape == exp_obs.shape
    np.testing.assert_allclose(obs, exp_obs, rtol=0, atol=1e-6)  # float32 of the same numbers
    np.testing.assert_array_equal(obs[: len(alpha)], exp_obs[: len(alpha)])  # joint angles: no trig
    assert isinstance(reward, float) and abs(reward - exp_reward) <= ATOL
    assert set(info) == set(exp_info)
    for key in ("x", "y", "theta", "theta_unwrapped", "dx", "dtheta", "time"):
        assert isinstance(info[key], float) and abs(info[key] - exp_info[key]) <= ATOL, key
    assert info["rejected"] is exp_info["rejected"]
    np.testing.assert_array_equal(info["at_limit"], exp_info["at_limit"])
    assert info["at_limit"].dtype == bool


def random_walk(env: SnakeEnv, steps: int, seed: int) -> int:
    """Steps the env and the old computation side by side over a random walk with resets (random
    starts, some with a given theta), checking each step; returns how many steps were rejected."""
    rng = np.random.default_rng(seed)
    memo = StepMemo(env.robot)
    rejected = 0
    env.reset(seed=seed)
    for i in range(steps):
        if i % 97 == 96:
            options = {"theta": float(rng.uniform(-4, 4))} if rng.random() < 0.5 else None
            env.reset(seed=int(rng.integers(1000)), options=options)
        action = int(rng.integers(env.action_space.n))
        pose, alpha = env.pose, np.array(env.alpha)
        expected = old_step(env, memo, pose, alpha, env.theta_unwrapped, env.time, action)
        got = env.step(action)
        assert_same_step(got, expected)
        np.testing.assert_allclose(env.pose, expected[0], rtol=0, atol=ATOL)
        np.testing.assert_array_equal(env.alpha, expected[1])
        rejected += got[4]["rejected"]
    return rejected


@pytest.mark.parametrize("robot", ["wheeled", "swimmer"])
@pytest.mark.parametrize("task", TASKS)
def test_the_fast_step_equals_the_old_computation_over_a_random_walk(robot, task):
    t_interval = 2.0 if robot == "wheeled" else 4.0
    env = SnakeEnv(robot=robot, task=task, t_interval=t_interval)
    random_walk(env, 600, seed=len(task))
    assert env.step_memo.hits > 300  # the walk revisits its joint states


def test_the_fast_step_with_rejected_steps_random_theta_and_no_theta_observed():
    rejecting = SnakeEnv(robot=WheeledSnake(singularity_margin=0.3), task="forward", t_interval=2.0)
    assert random_walk(rejecting, 600, seed=1) > 0
    random_walk(SnakeEnv(robot="swimmer", randomize_theta=True, task="rotate_right"), 300, seed=2)
    blind = SnakeEnv(robot="swimmer", observe_theta=False)
    random_walk(blind, 300, seed=3)
    assert blind.observation_space.shape == (2,)


def test_the_fast_step_equals_the_step_through_advance():
    """A subclass that overrides `_advance` (a simulator's seam) steps through it: with the exact
    step behind it, the same numbers as the fast path."""

    class Advanced(SnakeEnv):
        def _advance(self, alpha_dot):
            return super()._advance(alpha_dot)

    fast, slow = SnakeEnv(robot="wheeled", t_interval=2.0), Advanced(robot="wheeled", t_interval=2.0)
    assert fast._remembers and not slow._remembers
    rng = np.random.default_rng(5)
    for env in (fast, slow):
        env.reset(seed=4)
    for _ in range(300):
        action = int(rng.integers(8))
        a, b = fast.step(action), slow.step(action)
        np.testing.assert_allclose(a[0], b[0], rtol=0, atol=1e-6)
        assert abs(a[1] - b[1]) <= ATOL
        for key in ("x", "y", "theta", "theta_unwrapped", "dx", "dtheta", "time"):
            assert abs(a[4][key] - b[4][key]) <= ATOL
        np.testing.assert_array_equal(fast.alpha, slow.alpha)
    assert np.array(fast._path).shape == np.array(slow._path).shape == (301, 2)


def test_a_reward_of_ones_own_and_a_replaced_reward_are_used():
    class Doubled(RewardConfig):
        def __call__(self, dx, dtheta, theta_new):
            return 2 * super().__call__(dx, dtheta, theta_new)

    plain, doubled = SnakeEnv(), SnakeEnv()
    doubled.reward_fn = Doubled("forward")
    plain.reset(seed=0)
    doubled.reset(seed=0)
    for action in (1, 5, 7, 2):
        assert doubled.step(action)[1] == 2 * plain.step(action)[1]
    plain.reward_fn = RewardConfig("rotate_left")
    memo = StepMemo(plain.robot)
    expected = old_step(plain, memo, plain.pose, np.array(plain.alpha), plain.theta_unwrapped, plain.time, 3)
    assert abs(plain.step(3)[1] - expected[3]) <= ATOL


def test_actions_are_checked_as_before():
    env = SnakeEnv()
    env.reset(seed=0)
    for good in (3, np.int64(3), np.int32(3), np.uint8(3), np.array(3), True):
        env.step(good)
    for bad in (-1, 8, 3.0, np.float64(3), "3", None, np.array([3])):
        with pytest.raises(ValueError, match="action must be an integer"):
            env.step(bad)


def test_setting_pose_and_alpha_then_stepping_steps_from_there():
    env = SnakeEnv(robot="swimmer")
    env.reset(seed=0)
    for action in range(8):
        env.step(action)
    alpha, pose = np.array([0.3, -0.4]), np.array([1.0, 2.0, 0.5])
    env.alpha, env.pose = alpha, pose
    expected = old_step(env, StepMemo(env.robot), pose, alpha, env.theta_unwrapped, env.time, 2)
    assert_same_step(env.step(2), expected)
    pose_read = env.pose
    pose_read[0] = 99.0  # a read is a copy
    assert env.pose[0] != 99.0
    with pytest.raises(ValueError):  # a joint state's angles are shared with the env's memory
        env.alpha[0] = 0.0


def test_the_joint_state_table_is_bounded_and_the_numbers_stay():
    env = SnakeEnv(robot="wheeled", t_interval=2.0)
    env._max_joint_states = 3
    random_walk(env, 400, seed=7)
    assert len(env._joint_states) <= 3


@pytest.mark.parametrize("env_id", ["snake_dqn/WheeledSnake-v0", "snake_dqn/Swimmer-v0"])
def test_gym_make_adds_only_what_it_adds_for_every_env(env_id):
    """The registered env under gym.make: the wrappers CartPole gets, and the fast path inside."""
    ours, cartpole = gym.make(env_id), gym.make("CartPole-v1")
    assert wrapper_names(ours)[:-1] == wrapper_names(cartpole)[:-1]
    assert ours.unwrapped._remembers
    ours.reset(seed=0)
    obs, reward, terminated, truncated, info = ours.step(0)
    assert ours.observation_space.contains(obs) and isinstance(reward, float)


def wrapper_names(env) -> list[str]:
    names = []
    while isinstance(env, gym.Wrapper):
        names.append(type(env).__name__)
        env = env.env
    return [*names, type(env).__name__]


# ---------------------------------------------------------------------------- the vector env


def vector_pair(k: int, max_episode_steps=20, **kwargs):
    """The vector env's fast path beside its step through `_advance` (StepMemo.step, the
    computation the fast path replaces), same settings and seeds."""
    fast, reference = (SnakeVectorEnv(k, max_episode_steps=max_episode_steps, **kwargs) for _ in range(2))
    reference._remembers = False
    assert fast._remembers
    return fast, reference


def assert_same_vector_steps(fast, reference, steps: int, seed: int, mutate=False) -> int:
    rng = np.random.default_rng(seed)
    for env in (fast, reference):
        env.reset(seed=seed)
    rejected = 0
    for i in range(steps):
        actions = rng.integers(fast.single_action_space.n, size=fast.num_envs)
        if mutate and i % 37 == 36:  # joint angles set in place or whole from outside the step
            alpha = fast.robot.start_shape() * rng.uniform(0.2, 0.8)
            for env in (fast, reference):
                env.alpha[0] = alpha
        got, expected = fast.step(actions), reference.step(actions)
        for a, b in zip(got[:4], expected[:4]):
            np.testing.assert_array_equal(a, b)
        assert got[4].keys() == expected[4].keys()
        for key in got[4]:
            np.testing.assert_array_equal(got[4][key], expected[4][key], err_msg=key)
        np.testing.assert_array_equal(fast.pose, reference.pose)
        np.testing.assert_array_equal(fast.alpha, reference.alpha)
        rejected += int(got[4]["rejected"].sum())
    return rejected


@pytest.mark.parametrize("k", [1, 8])
@pytest.mark.parametrize(
    "robot,task", [("swimmer", "forward"), ("wheeled", "rotate_left"), ("swimmer", "backward")]
)
def test_the_vector_envs_fast_step_equals_its_step_through_the_memo(k, robot, task):
    t_interval = 2.0 if robot == "wheeled" else 4.0
    fast, reference = vector_pair(k, robot=robot, task=task, t_interval=t_interval)
    assert_same_vector_steps(fast, reference, 300, seed=k, mutate=True)
    # every step counted once, as the memo counts it
    assert fast.step_memo.hits + fast.step_memo.misses == 300 * k
    assert (fast.step_memo.hits, fast.step_memo.misses) == (
        reference.step_memo.hits,
        reference.step_memo.misses,
    )


def assert_same_with_rejections_a_full_table_and_set_state(fast, reference):
    """Rejected steps near the singular corner, a table too small for every state, and a state set
    from the reference: the fast env steps as the reference does throughout. Returns that state."""
    fast._joint_states = JointStateTable(StepMemo(fast.robot, max_entries=80), fast.action_values, 2.0)
    assert assert_same_vector_steps(fast, reference, 200, seed=3) > 0
    assert len(fast._joint_states) <= 10  # max_entries // 8 actions
    state = reference.get_state()
    fast.set_state(state)
    reference.set_state(state)
    assert_same_vector_steps(fast, reference, 50, seed=4)
    return state


def test_the_vector_envs_fast_step_with_rejections_a_full_table_and_set_state():
    fast, reference = vector_pair(3, robot=WheeledSnake(singularity_margin=0.3), t_interval=2.0)
    assert_same_with_rejections_a_full_table_and_set_state(fast, reference)


def test_the_vector_env_with_a_velocity_hook_steps_through_advance():
    fast, reference = vector_pair(4, robot="swimmer")
    for env in (fast, reference):
        env.velocity_hook = lambda alpha_dot: 0.5 * alpha_dot
    assert_same_vector_steps(fast, reference, 60, seed=5)
    assert len(fast._joint_states) == 0  # the hook's velocities are not action_values: not remembered


# ------------------------------------------------------------- the vector env's compiled step


def compiled_pair(k: int, max_episode_steps=20, **kwargs):
    """The vector env's compiled step (snake_dqn.envs.kernels) beside its numpy step, same settings."""
    fast = SnakeVectorEnv(k, max_episode_steps=max_episode_steps, compiled=True, **kwargs)
    reference = SnakeVectorEnv(k, max_episode_steps=max_episode_steps, compiled=False, **kwargs)
    assert fast._kernels() is not None and reference._kernels() is None
    return fast, reference


def assert_same_types(got, expected):
    """Every output of the compiled step has the numpy step's dtype and shape."""
    for a, b in zip(got[:4], expected[:4]):
        assert np.asarray(a).dtype == np.asarray(b).dtype and np.shape(a) == np.shape(b)
    for key in expected[4]:
        a, b = np.asarray(got[4][key]), np.asarray(expected[4][key])
        assert a.dtype == b.dtype and a.shape == b.shape, key


@pytest.mark.parametrize("k", [1, 8])
@pytest.mark.parametrize(
    "robot,task,kwargs",
    [
        ("swimmer", "forward", {}),
        ("wheeled", "rotate_left", {"t_interval": 2.0}),
        ("swimmer", "backward", {"randomize_theta": True}),
        ("wheeled", "rotate_right", {"t_interval": 2.0, "observe_theta": False}),
    ],
)
def test_the_compiled_step_equals_the_numpy_step_to_the_bit(k, robot, task, kwargs):
    """Episodes of 20 steps wrap around (next-step autoreset from random starts), joint angles are
    set from outside now and then, and each output has the numpy step's type."""
    fast, reference = compiled_pair(k, robot=robot, task=task, **kwargs)
    assert_same_vector_steps(fast, reference, 300, seed=k, mutate=True)
    # every step counted once, as the memo counts it
    assert (fast.step_memo.hits, fast.step_memo.misses) == (
        reference.step_memo.hits,
        reference.step_memo.misses,
    )
    assert fast.step_memo.hits + fast.step_memo.misses == 300 * k
    actions = np.zeros(k, dtype=np.int64)
    assert_same_types(fast.step(actions), reference.step(actions))
    assert fast._kernel_parameters is not None and reference._kernel_parameters is None


def test_the_compiled_step_wraps_theta_and_resets_where_numpy_does():
    """Long turning walks (theta crosses pi many times) and episodes of one step (every other step
    resets: reward 0, no motion, not truncated) on both robots."""
    for robot, t_interval in (("wheeled", 2.0), ("swimmer", 4.0)):
        fast, reference = compiled_pair(3, max_episode_steps=400, robot=robot, task="rotate_left",
                                        t_interval=t_interval, randomize_theta=True)  # fmt: skip
        for env in (fast, reference):
            env.reset(seed=1)
        rng = np.random.default_rng(1)
        gait = [6, 4, 1, 3]  # a loop in the joint plane: the robot turns a little every cycle
        for i in range(400):
            actions = np.full(3, gait[i % 4]) if i < 300 else rng.integers(8, size=3)
            got, expected = fast.step(actions), reference.step(actions)
            for key in expected[4]:
                np.testing.assert_array_equal(got[4][key], expected[4][key], err_msg=key)
            np.testing.assert_array_equal(got[1], expected[1])
        assert np.abs(fast.theta_unwrapped - fast.pose[:, 2]).max() > np.pi  # it did go round
        one, one_reference = compiled_pair(2, max_episode_steps=1, robot=robot, t_interval=t_interval)
        steps = assert_same_vector_steps(one, one_reference, 40, seed=2)
        assert steps >= 0
        obs, rewards, terminated, truncated, info = one.step(np.array([1, 2]))
        assert not terminated.any() and (truncated.all() or (rewards == 0).all())


def test_states_not_in_the_table_take_the_exact_step():
    """A joint state never seen (set from outside) is computed alone by the memo (a miss), equal to
    the robot's own exact step, and the table has it afterwards (the next step from it is a hit)."""
    fast, reference = compiled_pair(2, max_episode_steps=None, robot="swimmer")
    for env in (fast, reference):
        env.reset(seed=0)
    alpha = np.array([[0.123, -0.456], [0.7, 0.01]])
    for env in (fast, reference):
        env.alpha = alpha
    pose = fast.pose.copy()
    misses = fast.step_memo.misses
    actions = np.array([3, 5])
    got, expected = fast.step(actions), reference.step(actions)
    assert fast.step_memo.misses == misses + 2
    exact = fast.robot.step(pose, alpha, fast.action_values[actions], np.full(2, fast.t_interval))
    for k in range(2):  # computed alone: the robot's exact step for that row by itself
        alone = fast.robot.step(
            pose[k : k + 1], alpha[k : k + 1], fast.action_values[actions[k : k + 1]], np.array([4.0])
        )
        np.testing.assert_array_equal(fast.pose[k], alone.pose[0])
        np.testing.assert_array_equal(fast.alpha[k], alone.alpha[0])
    np.testing.assert_allclose(fast.pose, exact.pose, rtol=0, atol=ATOL)
    np.testing.assert_array_equal(got[0], expected[0])
    for env in (fast, reference):
        env.alpha = alpha
        env.pose = pose
    hits = fast.step_memo.hits
    got, expected = fast.step(actions), reference.step(actions)
    assert fast.step_memo.hits == hits + 2  # from the table now
    np.testing.assert_array_equal(fast.pose, reference.pose)


def test_the_compiled_step_with_rejections_a_full_table_set_state_and_a_new_table():
    fast, reference = compiled_pair(3, robot=WheeledSnake(singularity_margin=0.3), t_interval=2.0)
    state = assert_same_with_rejections_a_full_table_and_set_state(fast, reference)
    fast._joint_states = JointStateTable(fast.step_memo, fast.action_values, 2.0)  # the ids go stale
    for env in (fast, reference):
        env.set_state(state)
    assert_same_vector_steps(fast, reference, 50, seed=4)


def test_the_compiled_step_checks_actions_as_the_numpy_step():
    fast, reference = compiled_pair(2, robot="swimmer")
    for env in (fast, reference):
        env.reset(seed=0)
    for good in ([1, 2], np.array([1, 2], dtype=np.uint8), np.array([0, 7], dtype=np.int32)):
        np.testing.assert_array_equal(fast.step(good)[1], reference.step(good)[1])
    for bad in ([1, 8], [-1, 0], [1.0, 2.0], [True, False], [1], [[1, 2]], np.array([1, 2, 3])):
        for env in (fast, reference):
            before = env.get_state()
            with pytest.raises(ValueError, match="actions must be 2 integers"):
                env.step(bad)
            after = env.get_state()  # nothing moved
            np.testing.assert_array_equal(before["pose"], after["pose"])
            np.testing.assert_array_equal(before["elapsed"], after["elapsed"])


def test_the_compiled_step_leaves_what_it_cannot_do_to_numpy():
    """A reward of one's own, a velocity hook, a subclass with its own observation: the numpy step,
    with the same numbers; pose and alpha set whole are the env's own copies."""

    class Doubled(RewardConfig):
        def __call__(self, dx, dtheta, theta_new):
            return 2 * super().__call__(dx, dtheta, theta_new)

    fast, reference = compiled_pair(2, robot="swimmer")
    for env in (fast, reference):
        env.reward_fn = Doubled("forward")
    assert_same_vector_steps(fast, reference, 40, seed=6)
    assert fast._kernel_parameters is None
    for env in (fast, reference):
        env.reward_fn = RewardConfig("rotate_right")  # back to the package's reward: compiled again
    assert_same_vector_steps(fast, reference, 40, seed=7)
    assert fast._kernel_parameters[0] is fast.reward_fn

    class Own(SnakeVectorEnv):
        def _observation(self):
            return super()._observation() * 2

    assert not Own(2, compiled=True)._compiles
    with pytest.raises(ValueError, match="compiled must be"):
        SnakeVectorEnv(2, compiled="yes")
    alpha = np.zeros((2, 2))
    fast.alpha = alpha
    fast.step(np.array([1, 1]))
    assert (alpha == 0).all()  # not written through
    with pytest.raises(ValueError, match="alpha must have shape"):
        fast.alpha = np.zeros(2)


@pytest.mark.parametrize("wrap", ["perturbed", "delayed", "both"])
def test_perturbation_and_latency_wrappers_on_the_compiled_env(wrap):
    """The wrappers set the env's velocity hook: the compiled env steps in numpy under them, and
    they give the same numbers on either."""
    from snake_dqn.envs.delay import DelayedVectorEnv
    from snake_dqn.envs.perturb import Perturbation, PerturbedVectorEnv

    def wrapped(env):
        if wrap in ("perturbed", "both"):
            perturbation = Perturbation(velocity_scale=0.8, velocity_noise=0.1, pose_noise=0.01)
            env = PerturbedVectorEnv(env, perturbation, seed=3)
        if wrap in ("delayed", "both"):
            env = DelayedVectorEnv(env, 1)
        return env

    fast, reference = (wrapped(env) for env in compiled_pair(3, robot="wheeled", t_interval=2.0))
    for env in (fast, reference):
        env.reset(seed=5)
    rng = np.random.default_rng(5)
    for _ in range(60):
        actions = rng.integers(8, size=3)
        got, expected = fast.step(actions), reference.step(actions)
        for a, b in zip(got[:4], expected[:4]):
            np.testing.assert_array_equal(a, b)
        for key in expected[4]:
            np.testing.assert_array_equal(got[4][key], expected[4][key], err_msg=key)
    np.testing.assert_array_equal(fast.pose, reference.pose)


def test_the_goal_env_on_the_compiled_step():
    from snake_dqn.envs.goal import GoalVectorEnv

    fast = GoalVectorEnv(2, max_episode_steps=30, compiled=True, robot="swimmer", task="forward")
    reference = GoalVectorEnv(2, max_episode_steps=30, compiled=False, robot="swimmer", task="forward")
    assert fast._compiles
    assert_same_vector_steps(fast, reference, 80, seed=8)


def test_one_compiled_step_for_every_integer_type_and_layout_of_the_actions():
    """numba compiles a kernel per argument type: actions of any integer type or memory layout reach
    the one compiled for contiguous int64 (a second one costs a user 20-30 s on first use)."""
    from snake_dqn.envs import kernels

    fast, _ = compiled_pair(4, robot="swimmer", task="forward")
    fast.step(np.zeros(4, dtype=np.int64))
    compiled = set(kernels.vector_step.signatures)
    for actions in (np.ones(4, np.int32), np.full(4, 2, np.uint8), np.zeros(8, np.int64)[::2]):
        fast.step(actions)
    assert set(kernels.vector_step.signatures) == compiled
