import numpy as np
import pytest

from crackscope.params import RunParams


@pytest.fixture
def small():
    """A small strip that runs in well under a second."""
    return RunParams(L=20, W=120, a0=30, eps0=0.2)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
