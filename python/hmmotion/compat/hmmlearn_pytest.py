"""pytest plugin: run hmmlearn's own Gaussian HMM tests against ``hmmotion.compat.hmmlearn.GaussianHMM``.

    python -m pytest -p hmmotion.compat.hmmlearn_pytest --pyargs hmmlearn.tests.test_gaussian_hmm

The tests are the installed hmmlearn package's ``hmmlearn/tests/test_gaussian_hmm.py``, unchanged: the plugin
replaces ``hmmlearn.hmm.GaussianHMM`` (the name the tests call) by hmmotion's class before they run, and skips
the tests in ``EXCLUDED``, each with its reason. ``tests/python/test_compat_hmmlearn_suite.py`` runs it in CI
and checks that every other test passes.
"""

from __future__ import annotations

from typing import List, Tuple

#: (substring of the test's node id, reason): the tests of hmmlearn's suite that are not run.
EXCLUDED: List[Tuple[str, str]] = [
    (
        "TestGaussianHMMWithSphericalCovars",
        "covariance_type='spherical': hmmotion's core has diagonal and full Gaussians only (the issue asks for "
        "diag and full)",
    ),
    (
        "TestGaussianHMMWithTiedCovars",
        "covariance_type='tied': hmmotion's core has diagonal and full Gaussians only (the issue asks for diag "
        "and full)",
    ),
]


def pytest_configure(config):
    import hmmlearn.hmm

    from hmmotion.compat import hmmlearn as compat

    config.addinivalue_line("markers", "hmmotion_excluded: a test of hmmlearn's suite not run against hmmotion")
    hmmlearn.hmm._hmmlearn_GaussianHMM = hmmlearn.hmm.GaussianHMM
    hmmlearn.hmm.GaussianHMM = compat.GaussianHMM


def pytest_report_header(config):
    import hmmlearn

    return f"hmmlearn {hmmlearn.__version__}'s tests against hmmotion.compat.hmmlearn.GaussianHMM"


def pytest_collection_modifyitems(config, items):
    import pytest

    for item in items:
        for pattern, reason in EXCLUDED:
            if pattern in item.nodeid:
                item.add_marker(pytest.mark.skip(reason=f"excluded by hmmotion: {reason}"))
                break
