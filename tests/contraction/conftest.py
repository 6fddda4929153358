"""Fixtures shared by the contraction tests."""

import numpy as np
import pytest


@pytest.fixture
def rand_A():
    rng = np.random.default_rng(1234)
    return rng.normal(size=(3, 3))
