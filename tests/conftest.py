import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

sys.path.insert(0, str(Path(__file__).parent))

# tests/test_properties.py: the same cases on every run and every machine (derandomize: the examples
# follow from the test itself), no example database written into the tree, no deadline (a loaded
# 2-core machine is not a failure), and few enough examples to keep the suite fast.
settings.register_profile("snake_dqn", derandomize=True, database=None, deadline=None, max_examples=60)
settings.load_profile("snake_dqn")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
