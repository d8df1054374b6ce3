"""The preflight's own expansion of a sweep, on Hydra's public override parser."""

import pytest
from hydra.core.override_parser.overrides_parser import OverridesParser

from snake_dqn.run.preflight import CommandLineError, sweep_jobs


def jobs(*overrides):
    return sweep_jobs(OverridesParser.create().parse_overrides(list(overrides)))


def test_a_sweep_is_the_product_of_its_keys_in_order():
    assert jobs("robot=wheeled,swimmer", "task=forward", "seed=range(0,2)") == [
        ["robot=wheeled", "task=forward", "seed=0"],
        ["robot=wheeled", "task=forward", "seed=1"],
        ["robot=swimmer", "task=forward", "seed=0"],
        ["robot=swimmer", "task=forward", "seed=1"],
    ]


def test_a_later_override_of_a_key_replaces_the_earlier_in_its_place():
    # the experiment's sweeper params come first, the command line's after them
    assert jobs("+pair=a,b", "n_seeds=32", "+pair=b", "agent.lr=choice(0.1,0.2)") == [
        ["+pair=b", "n_seeds=32", "agent.lr=0.1"],
        ["+pair=b", "n_seeds=32", "agent.lr=0.2"],
    ]


def test_a_continuous_sweep_is_refused_in_one_line():
    with pytest.raises(CommandLineError, match=r"agent.lr=interval\(0.1,0.2\) is a continuous sweep"):
        jobs("agent.lr=interval(0.1,0.2)")
