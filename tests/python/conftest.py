import os

import numpy as np
import pytest

# the tests must exercise the installed package, never the source tree's python/ folder
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def rng():
    return np.random.default_rng(0)


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: longer tests (skipped by HMMOTION_FAST=1)")
