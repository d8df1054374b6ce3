"""The flop count behind make bench's update-against-matmul row and docs/benchmarks.md's scale
estimates (experiments/bench.py): the formula by hand, and the matmuls timed are the ones counted."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import bench  # noqa: E402


def test_a_reliable_update_by_hand():
    # 5-50-10-1: a forward pass is 2 (250 + 500 + 10) = 1520 flops a row; Double DQN's target runs it
    # through both networks for 32 rows x 8 actions; Q(s, a) once for 32 rows; the backward pass
    # 2 x 1520 less the first layer's input gradient (2 x 250) a row
    assert bench.update_flops([5, 50, 10, 1], 8, 32, True) == 2 * 32 * 8 * 1520 + 32 * 1520 + 32 * 2540
    assert bench.update_flops([5, 50, 10, 1], 8, 8, False) == 8 * 8 * 1520 + 8 * 1520 + 8 * 2540


@pytest.mark.parametrize(
    "widths, n_actions, batch, double",
    [([5, 50, 10, 1], 8, 32, True), ([5, 50, 10, 1], 8, 8, False), ([7, 128, 64, 1], 26, 16, True)],
)
def test_the_timed_matmuls_are_the_counted_flops(widths, n_actions, batch, double):
    n_seeds = 3
    plan = bench.matmul_plan(widths, n_actions, batch, double, n_seeds)
    flops = 0
    for left, right, out in plan:
        k, m, inner = left.shape
        assert right.shape == (k, inner, out.shape[2]) and out.shape[:2] == (k, m) and k == n_seeds
        flops += 2 * m * inner * out.shape[2]
    assert flops == bench.update_flops(widths, n_actions, batch, double)
