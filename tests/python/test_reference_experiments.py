"""Smoke tests of seed 000's experiments (python -m hmmotion.experiments.verbs / lasa_scenes --quick): they run,
write their tables and figures, and their quick-mode results are sane (computed, not stored)."""

import subprocess
import sys

import numpy as np
import pytest
from figures import check_png  # noqa: E402 - tests/python/figures.py

from hmmotion.datasets.lasa_scenes import SHAPE_KINDS
from hmmotion.datasets.verbs import VERB_FRAMES


def _png(path):
    assert path.exists() and path.stat().st_size > 2000, path
    check_png(path)


@pytest.fixture(scope="module")
def verbs_quick(tmp_path_factory):
    from hmmotion.experiments import verbs

    out = tmp_path_factory.mktemp("verbs")
    return out, verbs.run(out, random_state=0, quick=True, progress=False)


def test_verbs_quick_learns_the_papers_frames_and_recognises(verbs_quick):
    out, res = verbs_quick
    text = (out / "reference_verbs.md").read_text()
    for part in ("Table 2", "Fig. 12", "Table 3", "34/35"):
        assert part in text
    for name in ("verbs_fig8_type_likelihood", "verbs_fig9_weights", "verbs_fig12_generation_error"):
        _png(out / "reference_figures" / f"{name}.png")
    verbs = res["config"]["verbs"]
    assert {VERB_FRAMES[v] for v in verbs} == {"C1", "C2", "C3"}
    assert res["frame_types"] == {v: VERB_FRAMES[v] for v in verbs}
    assert res["landmark_accuracy"] >= 0.9
    for subject, acc in res["recognition"].items():
        assert acc >= 0.5, (subject, acc)
    for v, errs in res["generation_error"].items():
        # seed 000 eq. 14 in pixels of a 320 x 240 image: a model that learned anything stays well inside the image
        assert len(errs) == len(res["config"]["sizes"]) and np.isfinite(errs).all() and max(errs) < 60, (v, errs)


def test_lasa_scenes_quick(tmp_path):
    from hmmotion.experiments import lasa_scenes

    res = lasa_scenes.run(tmp_path, random_state=0, quick=True, progress=False)
    text = (tmp_path / "reference_lasa.md").read_text()
    assert "hmmlearn" in text and "DTW-1NN" in text
    _png(tmp_path / "reference_figures" / "lasa_scenes_accuracy.png")
    _png(tmp_path / "reference_figures" / "lasa_scenes_examples.png")
    assert {SHAPE_KINDS[s] for s in res["config"]["shapes"]} == {"C1", "C2", "C3"}
    assert res["frame_type_accuracy"] >= 5 / 6
    assert res["landmark_accuracy"] >= 0.9
    assert res["recognition"] >= 0.8
    for k in ("hmmlearn", "hmmlearn_naive", "dtw"):
        assert 0.0 <= res[k] <= 1.0
    # issue 20: hmmlearn at its best documented recipe, the naive one as a labelled second column
    assert "hmmlearn best label" in text and "hmmlearn naive label" in text and 'init_params=\\"\\"' not in text
    assert 'init_params=""' in text
    per = res["per_shape"]
    assert sum(r["n"] for r in per.values()) == len(res["config"]["folds"]) * len(per)


@pytest.mark.parametrize("name", ["verbs", "lasa_scenes"])
def test_experiments_are_runnable_as_modules(name):
    r = subprocess.run(
        [sys.executable, "-m", f"hmmotion.experiments.{name}", "--help"], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr
    assert "--quick" in r.stdout and "--out" in r.stdout
