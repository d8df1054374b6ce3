"""The suite's own scheduling (tests/conftest.py): every test once, in worker k's part as
pytest-xdist's worksteal cuts the collection, the long tests on the busy workers."""

from types import SimpleNamespace

import conftest
import pytest


def _item(nodeid: str, fixtures=("tmp_path",)):
    return SimpleNamespace(nodeid=nodeid, fixturenames=list(fixtures))


def _collection(short: int = 90) -> list:
    items = [_item(f"tests/test_x.py::test_{i}", () if i % 3 else ("tmp_path",)) for i in range(short)]
    long = [_item(name) for name in [*conftest.SLOW, *conftest.WAITS]]
    return items[:40] + long + items[40:]  # the long tests mid-collection, as they are collected


@pytest.mark.parametrize("workers", [1, 2, 3, 4])
def test_each_test_once_and_each_part_of_worksteals_size(workers, monkeypatch):
    monkeypatch.setattr(conftest, "_cores", lambda: 2)
    items = _collection()
    before = list(items)
    conftest.pytest_collection_modifyitems(None, SimpleNamespace(workerinput={"workercount": workers}), items)
    assert sorted(map(id, items)) == sorted(map(id, before))
    parts = conftest._parts(before, workers, min(workers, 2), spare=workers > 2)
    sizes, left = [], len(before)
    for k in range(workers):
        sizes.append(left // (workers - k))
        left -= sizes[-1]
    assert [len(part) for part in parts] == sizes
    assert [item for part in parts for item in part] == items


def test_the_long_tests_go_to_the_busy_workers_and_the_spare_gets_the_waits_and_light_ones(monkeypatch):
    monkeypatch.setattr(conftest, "_cores", lambda: 2)
    parts = conftest._parts(_collection(), 3, 2, spare=True)
    names = [{item.nodeid for item in part} for part in parts]
    assert set(conftest.SLOW) <= names[0] | names[1] and not set(conftest.SLOW) & names[2]
    assert set(conftest.WAITS) <= names[2]
    others = [item for item in parts[2] if item.nodeid not in conftest.WAITS]
    assert others and not any(conftest.HEAVY_FIXTURES & set(item.fixturenames) for item in others)
    # each busy part starts with its long tests, the two loads within the longest test of each other
    load = [sum(conftest._seconds(item, conftest.SLOW) for item in part) for part in parts[:2]]
    assert abs(load[0] - load[1]) <= max(conftest.SLOW.values())
    for part in parts[:2]:
        firsts = [conftest._seconds(item, conftest.SLOW) for item in part]
        assert firsts == sorted(firsts, reverse=True)


def test_without_a_spare_the_waits_count_as_long_tests(monkeypatch):
    monkeypatch.setattr(conftest, "_cores", lambda: 2)
    parts = conftest._parts(_collection(), 2, 2, spare=False)
    first = {item.nodeid for part in parts for item in part[:12]}
    assert set(conftest.WAITS) <= first


def test_a_worker_id_of_another_form_is_worker_0():
    assert conftest._number("gw3") == 3 and conftest._number("gw") == 0 and conftest._number("mybox") == 0
