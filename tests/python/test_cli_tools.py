"""The command line's tool commands (issue 20): --version, help with defaults, experiment, validate, sample,
generate from a plain HMM, ik, plot (PNG size and dpi), output hygiene, and the progress-bar policy."""

import argparse
import json
import subprocess
import sys

import numpy as np
import pytest
from figures import check_png  # noqa: E402 - tests/python/figures.py
from PIL import Image as PIL_Image  # noqa: E402

import hmmotion
from hmmotion import GaussianHMM, MotionRecognizer, cli
from hmmotion.datasets import load_lasa, verbs
from hmmotion.scenes import save_demonstrations


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli_tools")
    s = load_lasa("GShape")["GShape"]
    demos = hmmotion.time_normalize([np.asarray(p, float) for p in s.pos], 80)
    feats = [hmmotion.dynamic_features(x, s.dt) for x in demos]
    m = GaussianHMM(6, n_iter=8).fit(feats, feature_layout=hmmotion.feature_layout(2, s.dt))
    m.save(d / "g.json")
    np.savetxt(d / "f0.csv", feats[0], delimiter=",")
    ta = verbs.training_set(4, random_state=0, verbs=("raise", "jump-over"))
    all_demos = [x for v in ta for x in ta[v]]
    save_demonstrations(d / "demos.json", all_demos)
    MotionRecognizer(n_states=(4,), n_iter=5).fit(all_demos).save(d / "rec.json")
    return d


def test_version_and_python_dash_m():
    for mod in ("hmmotion", "hmmotion.cli"):
        r = subprocess.run([sys.executable, "-m", mod, "--version"], capture_output=True, text=True)
        assert r.returncode == 0 and r.stdout.strip() == f"hmmotion {hmmotion.__version__}", r.stderr


def test_every_option_with_a_default_shows_it_in_the_help():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert {"experiment", "validate", "sample", "ik", "plot", "generate", "fit"} <= set(sub.choices)
    for name, p in sub.choices.items():
        text = p.format_help()
        for a in p._actions:
            if a.help is None and a.dest != "help":
                pytest.fail(f"hmmotion {name} {a.option_strings or a.dest}: no help text")
            if a.option_strings and not a.required and a.default not in (None, False, argparse.SUPPRESS):
                assert f"(default: {a.default})" in " ".join(text.split()), f"hmmotion {name} {a.option_strings}"
        assert "issue" not in text.lower() and ".py" not in text, f"hmmotion {name}: internal names in the help"


def test_experiment_lists_and_runs(tmp_path, capsys):
    from hmmotion.experiments import EXPERIMENTS

    assert cli.main(["experiment"]) == 0
    listing = capsys.readouterr().out
    for name in EXPERIMENTS:
        assert name in listing
    assert cli.main(["experiment", "no-such"]) == 2
    assert "unknown name" in capsys.readouterr().err
    pytest.importorskip("movement_primitives")
    out = tmp_path / "ml"
    assert cli.main(["experiment", "movement-library", "--quick", "--out", str(out), "--shapes", "Angle"]) == 0
    assert (out / "movement_library.md").exists()
    pngs = sorted(out.rglob("*.png"))
    assert pngs
    for p in pngs:
        check_png(p)


def test_validate_names_each_file_and_fails_on_a_bad_one(files, capsys):
    good = [str(files / n) for n in ("g.json", "demos.json", "rec.json")]
    assert cli.main(["validate", *good]) == 0
    out = capsys.readouterr().out
    assert "valid GaussianHMM v1: 6 states, 6 dims" in out
    assert "valid demonstrations v1: 8 demonstrations of 2 labels" in out
    assert "valid MotionRecognizer v1: 2 motions" in out
    bad = files / "bad.json"
    doc = json.loads((files / "g.json").read_text())
    doc["version"] = 99
    bad.write_text(json.dumps(doc))
    assert cli.main(["validate", str(files / "g.json"), str(bad), str(files / "f0.csv")]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("6 states, 6 dims, diag, left-to-right")
    assert "INVALID" in out[1] and "version" in out[1].lower()
    assert "INVALID" in out[2] and "not a JSON document" in out[2]


def test_sample_and_generate_from_a_plain_hmm(files, tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert cli.main(["sample", str(files / "g.json"), "--frames", "30", "--random-state", "3", "--out", str(a)]) == 0
    assert cli.main(["sample", str(files / "g.json"), "--frames", "30", "--random-state", "3", "--out", str(b)]) == 0
    x = np.loadtxt(a, delimiter=",", skiprows=1)
    assert x.shape == (30, 6) and a.read_text() == b.read_text()
    capsys.readouterr()
    assert cli.main(["sample", str(files / "g.json"), "--frames", "5", "--states"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "x0,x1,x2,x3,x4,x5,state" and len(lines) == 6
    g = tmp_path / "gen.csv"
    assert cli.main(["generate", str(files / "g.json"), "--frames", "40", "--start", "1,2", "--out", str(g)]) == 0
    y = np.loadtxt(g, delimiter=",", skiprows=1)
    ref = GaussianHMM.load(files / "g.json").generate(n_frames=40, start=np.array([1.0, 2.0]))
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-5 * (1 + np.abs(ref).max()))
    assert cli.main(["generate", str(files / "rec.json")]) == 2  # a recogniser needs --label ...
    assert "--label: required" in capsys.readouterr().err


def test_score_and_info_output_hygiene(files, capsys):
    assert cli.main(["score", str(files / "g.json"), str(files / "f0.csv")]) == 0
    line = capsys.readouterr().out.strip()
    assert "states" not in line and line.endswith(tuple("0123456789"))
    assert cli.main(["score", str(files / "g.json"), str(files / "f0.csv"), "--path"]) == 0
    assert ", states [0, " in capsys.readouterr().out
    assert cli.main(["info", str(files / "g.json")]) == 0
    out = capsys.readouterr().out
    assert "e+300" not in out and "e+000" not in out and "unbounded" in out


def test_ik_solves_a_reachable_pose_and_reports_an_unreachable_one(capsys):
    assert cli.main(["ik", "panda", "--position", "0.5,0.1,0.4", "--quaternion", "1,0,0,0"]) == 0
    out = capsys.readouterr().out
    assert "solved" in out
    q = np.array([float(v) for v in out.splitlines()[1].split("=")[1].split(",")])
    from hmmotion import robots

    robot = robots.load("panda")
    pose = robot.frame_pose(q, robot.frame_id(robots.spec("panda").end_effector))
    np.testing.assert_allclose(
        pose[0] if isinstance(pose, tuple) else np.asarray(pose)[:3, 3], [0.5, 0.1, 0.4], atol=1e-4
    )
    assert cli.main(["ik", "panda", "--position", "3,0,0"]) == 1
    assert "infeasible" in capsys.readouterr().out
    assert cli.main(["ik", "panda", "--position", "1,2"]) == 2
    assert "--position: expected 3" in capsys.readouterr().err
    assert cli.main(["ik", "nowhere.urdf", "--position", "0,0,0"]) == 2


def test_plot_writes_figures_of_every_kind(files, tmp_path):
    runs = {
        "model": ["plot", str(files / "g.json"), "--data", str(files / "f0.csv")],
        "recognizer": ["plot", str(files / "rec.json"), "--demos", str(files / "demos.json")],
        "demos": ["plot", str(files / "demos.json")],
        "trajectory": ["plot", str(files / "f0.csv")],
        "ranking": ["plot", str(files / "rec.json"), "--rank", str(files / "demos.json"), "--index", "5"],
    }
    for name, argv in runs.items():
        out = tmp_path / f"{name}.png"
        assert cli.main([*argv, "--out", str(out)]) == 0, name
        check_png(out)
    assert cli.main(["plot", str(files / "g.json"), "--rank", str(files / "demos.json"), "--out", str(out)]) == 2


def test_progress_bars_off_in_pipes_and_ci_and_end_at_the_true_count(monkeypatch, capsys):
    from hmmotion import _progress

    monkeypatch.delenv("HMMOTION_PROGRESS", raising=False)
    monkeypatch.setenv("CI", "true")
    assert not _progress.enabled(True)
    monkeypatch.delenv("CI")
    assert not _progress.enabled(True)  # pytest's stderr is not a terminal
    assert not _progress.enabled(False)
    monkeypatch.setenv("HMMOTION_PROGRESS", "1")
    assert _progress.enabled(True) and not _progress.enabled(False)
    rng = np.random.default_rng(0)
    X = [np.cumsum(rng.normal(size=(40, 2)), axis=0) for _ in range(4)]
    m = GaussianHMM(3, n_iter=200, tol=1e-1, verbose=True).fit(X)
    assert m.monitor_.converged and m.monitor_.iter < 200
    err = capsys.readouterr().err
    n = m.monitor_.iter
    assert f"{n}/{n}" in err and "/200" not in err.split("\r")[-1]
    monkeypatch.setenv("HMMOTION_PROGRESS", "0")
    GaussianHMM(3, n_iter=5, verbose=True).fit(X)
    assert "Baum-Welch" not in capsys.readouterr().err


def test_simulate_writes_frames_and_a_video(tmp_path, capsys):
    """hmmotion simulate: the drawing experiment's committed models run in MuJoCo, replayed to PNG frames and MP4."""
    from pathlib import Path

    sim = pytest.importorskip("hmmotion.sim")
    ok, why = sim.rendering_available()
    if not ok:
        pytest.skip(why)
    models = Path(__file__).resolve().parents[2] / "bench" / "results" / "smc_drawing"
    frames = tmp_path / "frames"
    argv = ["simulate", str(models), "--duration", "1.0", "--fps", "5", "--width", "160", "--height", "120"]
    assert cli.main([*argv, "--out", str(frames)]) == 0
    out = capsys.readouterr().out
    assert "horizontal, proposed+gentle, board +0.0 cm" in out and "wrote 6 PNG frames" in out
    pngs = sorted(frames.glob("frame_*.png"))
    assert len(pngs) == 6
    with PIL_Image.open(pngs[0]) as im:
        assert im.size == (160, 120)
    pytest.importorskip("imageio_ffmpeg")
    assert cli.main([*argv, "--out", str(tmp_path / "run.mp4")]) == 0
    assert (tmp_path / "run.mp4").stat().st_size > 1000
    assert cli.main(["simulate", str(tmp_path), "--out", str(frames)]) == 2  # no models there
    assert "has no hmm_horizontal.json" in capsys.readouterr().err
