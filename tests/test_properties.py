"""Properties checked on many generated cases (hypothesis, the profile of tests/conftest.py: derandomized,
so every run tries the same cases): the replay ring buffer against a list of the last N transitions,
sampling without replacement, NStepBuffer against the n-step sum written out, and SE(2) composition
against products of 3x3 homogeneous matrices."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from snake_dqn.dqn.agent import NStepBuffer
from snake_dqn.dqn.replay import ReplayMemory
from snake_dqn.robots.base import se2_compose, wrap_angle

# ---------------------------------------------------------------- the replay ring buffer


@st.composite
def replay_histories(draw):
    """A memory's capacity, its seeds, and a history of adds, each with the seeds it stores for."""
    capacity = draw(st.integers(1, 12))
    n_seeds = draw(st.integers(1, 3))
    seeds = draw(st.lists(st.integers(0, 2**16), min_size=n_seeds, max_size=n_seeds))
    masks = draw(
        st.lists(st.lists(st.booleans(), min_size=n_seeds, max_size=n_seeds), min_size=0, max_size=40)
    )
    return capacity, seeds, masks


def fill(capacity, seeds, masks, obs_dim=2):
    """The memory after the adds of `masks`, and per seed the list of what it was given, in order:
    transition number t of the history carries t in every field, so a stored row names its add."""
    memory = ReplayMemory(capacity, obs_dim, seeds)
    given_to = [[] for _ in seeds]
    k = len(seeds)
    for t, mask in enumerate(masks):
        value = float(t)
        memory.add(
            np.full((k, obs_dim), value),
            np.full(k, t),
            np.full(k, value + 0.5),
            np.full((k, obs_dim), -value),
            discounts=np.full(k, 0.25),
            mask=np.array(mask),
        )
        for s in np.flatnonzero(mask):
            given_to[s].append(t)
    return memory, given_to


@given(replay_histories())
def test_the_ring_buffer_keeps_the_last_n_transitions_each_in_its_slot(history):
    capacity, seeds, masks = history
    memory, given_to = fill(capacity, seeds, masks)
    for s, added in enumerate(given_to):
        count = len(added)
        assert memory.size[s] == min(count, capacity)
        assert memory.position[s] == count % capacity
        # the i-th add of this seed sits in slot i mod N, overwritten only by a later add: the slots
        # hold exactly the last min(count, N) adds
        expected = {i % capacity: t for i, t in enumerate(added)}
        for slot, t in expected.items():
            assert memory.actions[s, slot] == t
            np.testing.assert_array_equal(memory.observations[s, slot], [t, t])
            np.testing.assert_array_equal(memory.next_observations[s, slot], [-t, -t])
            assert memory.rewards[s, slot] == t + 0.5 and memory.discounts[s, slot] == 0.25
        assert sorted(expected.values()) == added[-capacity:]
    assert len(memory) == min(memory.size)


@given(replay_histories(), st.integers(1, 12), st.booleans())
def test_a_minibatch_is_drawn_from_the_stored_transitions_only(history, batch_size, replacement):
    capacity, seeds, masks = history
    memory, given_to = fill(capacity, seeds, masks)
    if len(memory) == 0:
        with pytest.raises(ValueError, match="empty"):
            memory.sample(batch_size, replacement)
        return
    if not replacement and batch_size > len(memory):
        with pytest.raises(ValueError, match=f"cannot draw {batch_size} distinct"):
            memory.sample(batch_size, replacement)
        return
    batch = memory.sample(batch_size, replacement)
    assert batch.actions.shape == (len(seeds), batch_size)
    for s, added in enumerate(given_to):
        stored = added[-capacity:]
        drawn = batch.actions[s].tolist()
        assert set(drawn) <= set(stored)
        if not replacement:
            assert len(set(drawn)) == batch_size  # without replacement: no transition twice
        # every field of a row is the same transition's
        np.testing.assert_array_equal(batch.observations[s, :, 0], drawn)
        np.testing.assert_array_equal(batch.next_observations[s, :, 1], [-t for t in drawn])
        np.testing.assert_array_equal(batch.rewards[s], [t + 0.5 for t in drawn])


@given(st.integers(1, 30), st.integers(2**10, 2**20), st.data())
def test_sampling_without_replacement_is_a_draw_of_distinct_slots(capacity, seed, data):
    memory = ReplayMemory(capacity, 1, [seed, seed + 1])
    n_adds = data.draw(st.integers(1, 2 * capacity), label="adds")
    for t in range(n_adds):
        memory.add(np.full((2, 1), t), np.full(2, t), np.zeros(2), np.zeros((2, 1)))
    size = min(n_adds, capacity)
    batch_size = data.draw(st.integers(1, size), label="batch_size")
    for _ in range(3):
        index = memory.indices(batch_size, replacement=False)
        assert index.shape == (2, batch_size)
        assert (index >= 0).all() and (index < size).all()
        assert all(len(set(row)) == batch_size for row in index.tolist())
    # the whole memory drawn without replacement is a permutation of its slots
    whole = memory.indices(size, replacement=False)
    assert all(sorted(row) == list(range(size)) for row in whole.tolist())


# ---------------------------------------------------------------- n-step returns

# No subnormal floats: building an agent flushes them to zero for the whole process
# (torch.set_flush_denormal in snake_dqn/dqn/engines.py), and hypothesis refuses to draw them then.
finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False, allow_subnormal=False)


@given(
    st.integers(1, 6),
    st.floats(0.0, 1.0, allow_subnormal=False),
    st.integers(1, 3),
    st.lists(st.integers(0, 40), min_size=1, max_size=4),
    st.data(),
)
def test_n_step_returns_are_the_n_step_sum_written_out(n, gamma, n_seeds, episode_lengths, data):
    """Episodes of random rewards pushed one step at a time and flushed at their ends: every start of
    every episode is emitted once, in order, with sum_i gamma^i r_t+i over the n steps (or the fewer
    left before the end), the observation n steps on and gamma^n."""
    buffer = NStepBuffer(n, gamma)
    for length in episode_lengths:
        rewards = np.array(
            data.draw(
                st.lists(
                    st.lists(finite, min_size=n_seeds, max_size=n_seeds), min_size=length, max_size=length
                )
            )
        ).reshape(length, n_seeds)
        observations = np.arange(length + 1)[:, None] * 10.0 + np.arange(n_seeds)  # s_t of each seed
        emitted = []
        for t in range(length):
            emitted += buffer.push(observations[t], np.full(n_seeds, t), rewards[t], observations[t + 1])
            assert len(emitted) == max(0, t + 2 - n)  # a start is emitted once n steps follow it
        emitted += buffer.flush()
        assert buffer.pending == []
        assert len(emitted) == length
        for t, (obs, actions, ret, next_obs, discount) in enumerate(emitted):
            steps = min(n, length - t)
            naive = np.zeros(n_seeds)
            for i in range(steps):
                naive = naive + gamma**i * rewards[t + i]
            np.testing.assert_array_equal(obs, observations[t])
            np.testing.assert_array_equal(actions, np.full(n_seeds, t))
            np.testing.assert_allclose(ret, naive, rtol=1e-12, atol=1e-12)
            np.testing.assert_array_equal(next_obs, observations[t + steps])
            assert discount == pytest.approx(gamma**steps, rel=1e-12, abs=1e-300)


# ---------------------------------------------------------------- SE(2)

coordinate = st.floats(-100.0, 100.0, allow_nan=False, allow_infinity=False, allow_subnormal=False)
angle = st.floats(-20.0, 20.0, allow_nan=False, allow_infinity=False, allow_subnormal=False)
poses = st.tuples(coordinate, coordinate, angle).map(np.array)


def matrix(pose: np.ndarray) -> np.ndarray:
    """The 3x3 homogeneous matrix of a pose (x, y, theta)."""
    x, y, theta = pose
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])


def assert_same_pose(pose: np.ndarray, m: np.ndarray):
    """`pose` is the element of SE(2) the matrix m is (its angle up to whole turns)."""
    np.testing.assert_allclose(pose[:2], m[:2, 2], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose([np.cos(pose[2]), np.sin(pose[2])], [m[0, 0], m[1, 0]], atol=1e-9)
    np.testing.assert_allclose(m[:2, :2], matrix(pose)[:2, :2], atol=1e-9)  # a rotation, unsheared


@given(poses, poses)
def test_se2_composition_is_the_product_of_homogeneous_matrices(g, h):
    composed = se2_compose(g, h)
    assert_same_pose(composed, matrix(g) @ matrix(h))
    assert composed[2] == g[2] + h[2]  # the angle unwrapped: the env's dtheta adds up over steps
    # the identity on both sides
    np.testing.assert_allclose(se2_compose(g, np.zeros(3)), g, atol=1e-12)
    np.testing.assert_allclose(se2_compose(np.zeros(3), h), h, atol=1e-12)


@given(poses, poses, poses)
def test_se2_composition_is_associative_and_batches_as_one_at_a_time(f, g, h):
    left = se2_compose(se2_compose(f, g), h)
    right = se2_compose(f, se2_compose(g, h))
    assert_same_pose(left, matrix(f) @ matrix(g) @ matrix(h))
    np.testing.assert_allclose(left, right, rtol=1e-9, atol=1e-8)
    batch = se2_compose(np.stack([f, g, h]), np.stack([g, h, f]))
    for row, (a, b) in zip(batch, ((f, g), (g, h), (h, f))):
        np.testing.assert_array_equal(row, se2_compose(a, b))


@given(poses)
def test_a_pose_composed_with_its_inverse_is_the_identity(g):
    inverse = np.linalg.inv(matrix(g))
    local = np.array([inverse[0, 2], inverse[1, 2], -g[2]])
    np.testing.assert_allclose(se2_compose(g, local), [0.0, 0.0, 0.0], atol=1e-9)


@given(st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False, allow_subnormal=False))
def test_wrap_angle_lands_in_the_half_open_turn_on_the_same_direction(theta):
    wrapped = float(wrap_angle(theta))
    assert -np.pi < wrapped <= np.pi
    assert np.cos(wrapped) == pytest.approx(np.cos(theta), abs=1e-9)
    assert np.sin(wrapped) == pytest.approx(np.sin(theta), abs=1e-9)
