"""Learning outcomes (slow: real 5,000-iteration trainings). Run with `make test-slow`."""

import pytest
from hydra_utils import compose_train

from snake_dqn.train import train


def succeeding_seeds(tmp_path, overrides, robot, task):
    cfg = compose_train(
        [*overrides, f"robot={robot}", f"task={task}", "n_seeds=4", "write_gait_figure=false"]
    )
    return sum(m["eval"]["fraction_of_optimal"] >= 0.9 for m in train(cfg, tmp_path))


@pytest.mark.slow
def test_the_reliable_config_learns_where_table1_does_not(tmp_path):
    """Seeds (of four) reaching 90% of the optimal policy's displacement, wheeled rotate_left: the
    study measured 0 of 32 for Table 1 and 32 of 32 for the reliable config's ingredients."""
    reliable = succeeding_seeds(tmp_path / "reliable", ["+variant=reliable"], "wheeled", "rotate_left")
    table1 = succeeding_seeds(tmp_path / "table1", [], "wheeled", "rotate_left")
    assert reliable >= 3 and table1 == 0, (reliable, table1)
