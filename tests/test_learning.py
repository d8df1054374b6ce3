"""Learning outcomes (slow: real 5,000-iteration trainings). Run with `make test-slow`."""

import pytest
from hydra_utils import compose_train

from snake_dqn.report import analyse_job, load_job
from snake_dqn.train import train


def moving_seeds(tmp_path, overrides):
    cfg = compose_train([*overrides, "robot=swimmer", "task=forward", "n_seeds=3", "write_gait_figure=false"])
    train(cfg, tmp_path)
    job = load_job(tmp_path)
    job.cfg = cfg
    return sum(seed["moving"] for seed in analyse_job(job)["seeds"])


@pytest.mark.slow
def test_tuned_config_learns_moving_swimmer_gaits_where_table1_does_not(tmp_path):
    """Seeds whose loop moves at least 10% as fast as the best available gait, out of three."""
    tuned = moving_seeds(tmp_path / "tuned", ["+experiment=table1_tuned"])
    table1 = moving_seeds(tmp_path / "table1", [])
    assert tuned >= 2 and table1 < tuned, (tuned, table1)
