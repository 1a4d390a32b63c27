"""The documentation site (issue 20): ``mkdocs build --strict`` passes (a broken link, a missing page or a
docstring griffe cannot parse fails it), the pages hold what the nav promises, and every block of every tutorial
runs and prints what the page shows (the README runner of tests/python/test_readme.py)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from test_readme import blocks, run_markdown  # noqa: E402 - tests/python/test_readme.py

ROOT = Path(__file__).resolve().parents[2]
TUTORIALS = sorted((ROOT / "docs" / "tutorials").glob("*.md"))
pytest.importorskip("mkdocs", reason="the documentation site needs the docs extra")


def test_site_builds_strict_with_the_api_reference(tmp_path):
    site = tmp_path / "site"
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    r = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"), "-d", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    assert "WARNING" not in r.stderr, r.stderr[-3000:]
    page = (site / "api" / "hmm" / "index.html").read_text()
    # the reference is rendered from the numpydoc docstrings: GaussianHMM's parameters and its methods
    assert "GaussianHMM" in page and "n_states" in page and "covariance_type" in page and "score" in page
    viz = (site / "api" / "tools" / "index.html").read_text()
    assert "MotionViewer" in viz and "screenshot" in viz
    assert "seed 000 eq. 8" in (site / "papers" / "index.html").read_text()
    assert (site / "results" / "index.html").is_file()
    for t in TUTORIALS:
        assert (site / "tutorials" / t.stem / "index.html").is_file(), t.name


def test_one_tutorial_per_paper():
    names = [t.stem for t in TUTORIALS]
    for seed in ("000", "001", "002", "003"):
        assert any(n.startswith(f"seed{seed}") for n in names), (seed, names)
    for t in TUTORIALS:
        bs = blocks(t.read_text())
        # at least one Python block followed by the output it must print
        assert any(a[0] == "python" and b[0] == "" for a, b in zip(bs, bs[1:])), t.name


def test_every_picture_of_the_site_is_a_figure():
    from figures import check_png  # tests/python/figures.py: PNG, >= 150 dpi, a readable size

    pictures = sorted((ROOT / "docs").rglob("*.png"))
    assert pictures
    for p in pictures:
        check_png(p)


@pytest.mark.slow
@pytest.mark.parametrize("page", TUTORIALS, ids=[t.stem for t in TUTORIALS])
def test_tutorial_runs_and_prints_what_it_shows(page, tmp_path):
    (tmp_path / "bench").symlink_to(ROOT / "bench")  # the tutorials run from the repository's root
    assert run_markdown(page, tmp_path) >= 1
    shutil.rmtree(tmp_path, ignore_errors=True)
