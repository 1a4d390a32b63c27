"""hmmlearn's own tests/test_gaussian_hmm.py (from the installed hmmlearn package, not copied) against
hmmotion.compat.hmmlearn.GaussianHMM, through the pytest plugin hmmotion.compat.hmmlearn_pytest.

Every test of the file passes except the ones the plugin's EXCLUDED list names, which are skipped with their
reason; this test fails if any other test fails, errors or is skipped, or if too few ran.
"""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

pytest.importorskip("hmmlearn")
pytest.importorskip("sklearn")

from hmmotion.compat.hmmlearn_pytest import EXCLUDED  # noqa: E402


def test_hmmlearns_gaussian_hmm_tests_pass(tmp_path):
    report = tmp_path / "report.xml"
    env = dict(os.environ, HMMLEARN_SEED="0", PYTHONDONTWRITEBYTECODE="1")
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "-p",
        "hmmotion.compat.hmmlearn_pytest",
        "-p",
        "no:cacheprovider",
        "--pyargs",
        "hmmlearn.tests.test_gaussian_hmm",
        "-q",
        "-rs",
        f"--junitxml={report}",
    ]
    run = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-3000:]
    cases = ET.parse(report).getroot().iter("testcase")
    passed, skipped = [], []
    for case in cases:
        name = f"{case.get('classname')}::{case.get('name')}"
        bad = [c.tag for c in case if c.tag in ("failure", "error")]
        assert not bad, f"{name}: {bad}"
        if any(c.tag == "skipped" for c in case):
            assert any(p in name for p, _ in EXCLUDED), f"{name} skipped but not in EXCLUDED"
            skipped.append(name)
        else:
            assert not any(p in name for p, _ in EXCLUDED), f"{name} ran although EXCLUDED"
            passed.append(name)
    diag = [n for n in passed if "Diagonal" in n]
    full = [n for n in passed if "FullCovars" in n]
    # hmmlearn 0.3.3: 11 tests of the mixin x 2 implementations, and 2 more x 2 for diag
    assert len(diag) >= 26 and len(full) >= 22, (len(diag), len(full))
