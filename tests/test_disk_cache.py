"""The disk cache of exact computations (snake_dqn.common.disk_cache): a stored result is the
computation's, to the bit; any change of input is a new entry; a damaged entry is computed again."""

import numpy as np
import pytest

from snake_dqn.common import disk_cache
from snake_dqn.common.disk_cache import CACHE_ENV, cache_key, cached_arrays


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def counted(result):
    calls = []

    def compute():
        calls.append(1)
        return result

    return compute, calls


def test_a_result_is_computed_once_then_read_back_equal(cache):
    arrays = (np.linspace(0, 1, 7), np.arange(6, dtype=np.int64).reshape(2, 3))
    compute, calls = counted(arrays)
    first = cached_arrays("demo", "k1", compute)
    second = cached_arrays("demo", "k1", compute)
    assert len(calls) == 1 and (cache / "demo" / "k1.npz").is_file()
    for a, b, c in zip(arrays, first, second):
        assert np.array_equal(a, c) and a.dtype == c.dtype and np.array_equal(b, c)
    assert [p.name for p in (cache / "demo").iterdir()] == ["k1.npz"]  # no temporary file left


def test_the_key_changes_with_every_input():
    a = np.arange(4.0)
    base = cache_key(a, 0.99, "forward")
    assert cache_key(a.copy(), 0.99, "forward") == base
    assert cache_key(a + 1e-15 * (a > 2), 0.99, "forward") != base  # one bit of one element
    assert cache_key(a.astype(np.float32), 0.99, "forward") != base
    assert cache_key(a.reshape(2, 2), 0.99, "forward") != base
    assert cache_key(a, 0.9, "forward") != base
    assert cache_key(a, 0.99, "backward") != base


def test_the_source_digest_follows_the_code(tmp_path, monkeypatch):
    (tmp_path / "pkg").mkdir()
    module = tmp_path / "pkg" / "m.py"
    module.write_text("x = 1\n")
    monkeypatch.setattr(disk_cache, "_PACKAGE", tmp_path)
    before = disk_cache.source_digest.__wrapped__(("pkg",))
    module.write_text("x = 2\n")
    assert disk_cache.source_digest.__wrapped__(("pkg",)) != before


def test_a_damaged_entry_is_computed_again_and_replaced(cache):
    (cache / "demo").mkdir(parents=True)
    (cache / "demo" / "k1.npz").write_bytes(b"not a zip file")
    compute, calls = counted((np.ones(3),))
    assert np.array_equal(cached_arrays("demo", "k1", compute)[0], np.ones(3))
    assert np.array_equal(cached_arrays("demo", "k1", compute)[0], np.ones(3))
    assert len(calls) == 1


def test_off_computes_every_time_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, "off")
    monkeypatch.chdir(tmp_path)
    compute, calls = counted((np.ones(2),))
    cached_arrays("demo", "k1", compute)
    cached_arrays("demo", "k1", compute)
    assert len(calls) == 2 and list(tmp_path.iterdir()) == []


def test_a_folder_that_cannot_be_written_only_means_computing(tmp_path, monkeypatch):
    (tmp_path / "a_file").write_text("")
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "a_file" / "cache"))  # under a file: no folder
    compute, calls = counted((np.ones(2),))
    assert np.array_equal(cached_arrays("demo", "k1", compute)[0], np.ones(2))
    cached_arrays("demo", "k1", compute)
    assert len(calls) == 2


def test_the_yardsticks_solve_through_the_cache_is_the_solve(cache):
    from snake_dqn.analysis.gaits import lattice
    from snake_dqn.analysis.oracle import solve, solved
    from snake_dqn.envs import SnakeEnv

    env = SnakeEnv(robot="swimmer", task="rotate_left")
    _, next_state, motion = lattice(env.robot, env.action_values, env.t_interval, env.robot.start_shape())
    exact = solve(next_state, motion, env.reward_fn, 0.95, 128)
    for _ in range(2):  # computed and stored, then read back
        thetas, q = solved(next_state, motion, env.reward_fn, 0.95, 128)
        assert np.array_equal(thetas, exact[0]) and np.array_equal(q, exact[1])
    assert len(list((cache / "yardstick").glob("*.npz"))) == 1
    other = solved(next_state, motion, env.reward_fn, 0.9, 128)[1]  # another gamma: another entry
    assert len(list((cache / "yardstick").glob("*.npz"))) == 2 and not np.array_equal(other, exact[1])
