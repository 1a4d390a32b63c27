"""Reference-point-dependent HMMs (seed 000): frames, weighted EM, type/state selection, generation, recognition."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hmmotion
from hmmotion import (
    Demonstration,
    FrameType,
    InvalidArgumentError,
    LandmarkScene,
    ModelFileError,
    MotionRecognizer,
    ReferencePointHMM,
    _core,
)


# ---- a small scene generator with known answers (independent of hmmotion.datasets) ---------------------------
def _smooth(T, rng):
    s = np.linspace(0.0, 1.0, T)
    warp = 1.0 + 0.15 * rng.uniform(-1, 1)
    s = s**warp
    return s * s * (3 - 2 * s)


def make_demo(kind, rng, T=None):
    """kind: 'on' (C1: arc onto the landmark), 'closer' (C2: straight towards it), 'raise' (C3: straight up)."""
    K = int(rng.integers(3, 5))
    while True:
        objs = rng.uniform([20, 20], [300, 220], size=(K, 2))
        d = np.linalg.norm(objs[:, None] - objs[None], axis=-1) + np.eye(K) * 1e3
        if d.min() > 40:
            break
    traj = int(rng.integers(0, K))
    lm = int(rng.choice([k for k in range(K) if k != traj]))
    x0 = objs[traj]
    T = T or int(rng.integers(45, 70))
    s = _smooth(T, rng)[:, None]
    if kind == "on":
        goal = objs[lm] + [0.0, 20.0]
        path = x0 + (goal - x0) * s
        path[:, 1] += (50 + 10 * rng.uniform()) * np.sin(np.pi * s[:, 0])
        landmark = lm
    elif kind == "closer":
        goal = objs[lm] + (x0 - objs[lm]) * (0.25 + 0.05 * rng.uniform())
        path = x0 + (goal - x0) * s
        landmark = lm
    else:
        path = x0 + np.array([0.0, 60.0 + 10 * rng.uniform()]) * s
        landmark = None
    path = path + rng.normal(0.0, 0.4, path.shape)
    path[0] = x0
    return Demonstration(path, LandmarkScene(objs, centre=[160.0, 120.0]), traj, label=kind, landmark=landmark)


@pytest.fixture(scope="module")
def demos():
    rng = np.random.default_rng(7)
    return {k: [make_demo(k, rng) for _ in range(7)] for k in ("on", "closer", "raise")}


FAST = dict(n_states=(4, 6), n_iter=20, tol=1e-3)


# ---- frames --------------------------------------------------------------------------------------------------
def test_builtin_frames_match_the_paper():
    o, R = _core.frames.make_frame("C1", [100.0, 50.0], [70.0, 80.0], None)
    np.testing.assert_array_equal(o, [100, 50])
    np.testing.assert_array_equal(R, [[-1, 0], [0, 1]])  # x mirrored: x(0) left of the landmark
    o, R = _core.frames.make_frame("C2", [1.0, 1.0], [4.0, 5.0], None)
    np.testing.assert_allclose(R[:, 0], [0.6, 0.8])  # x axis towards x(0)
    z = _core.frames.to_frame(o, R, np.array([[4.0, 5.0, 3.0, 4.0]]))
    np.testing.assert_allclose(z, [[5.0, 0.0, 5.0, 0.0]], atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    d=st.sampled_from([2, 3]),
    kind=st.sampled_from(["C1", "C2", "C3", "C4"]),
    T=st.integers(1, 30),
    blocks=st.integers(1, 3),
    seed=st.integers(0, 2**32 - 1),
)
def test_to_frame_round_trips_and_preserves_lengths(d, kind, T, blocks, seed):
    rng = np.random.default_rng(seed)
    l, x0, c = (rng.normal(0, 50, d) for _ in range(3))
    o, R = _core.frames.make_frame(kind, l, x0, c)
    np.testing.assert_allclose(R.T @ R, np.eye(d), atol=1e-12)
    y = rng.normal(0, 20, (T, blocks * d))
    z = _core.frames.to_frame(o, R, y)
    np.testing.assert_allclose(_core.frames.from_frame(o, R, z), y, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(z[:, :d] - 0, axis=1), np.linalg.norm(y[:, :d] - o, axis=1), atol=1e-9)
    if blocks > 1:
        np.testing.assert_allclose(
            np.linalg.norm(z[:, d : 2 * d], axis=1), np.linalg.norm(y[:, d : 2 * d], axis=1), atol=1e-9
        )


def test_frame_errors_name_the_argument():
    with pytest.raises(InvalidArgumentError, match="landmark"):
        _core.frames.make_frame("C1", None, [1.0, 2.0], None)
    with pytest.raises(InvalidArgumentError, match="frame_type"):
        _core.frames.make_frame("C9", [0.0, 0.0], [1.0, 2.0], None)
    with pytest.raises(InvalidArgumentError, match="orthonormal"):
        _core.frames.to_frame([0.0, 0.0], [[1.0, 0.0], [0.0, 2.0]], np.zeros((3, 2)))
    with pytest.raises(InvalidArgumentError, match="y"):
        _core.frames.to_frame([0.0, 0.0], np.eye(2), np.zeros((3, 5)))


# ---- the weighted EM -----------------------------------------------------------------------------------------
def _candidate_sets(demos, kind="C1"):
    from hmmotion.reference import _candidates, builtin_frame_type

    ft = builtin_frame_type(kind)
    return [_candidates(ft, d.scene, d.trajector, d.features(), x0=d.positions[0])[1] for d in demos]


def test_weighted_em_is_monotone_and_weights_are_distributions(demos):
    cands = _candidate_sets(demos["on"])
    model = _core.HMMModel(5, 6, "diag", "left-to-right", 0, True)
    _core.learning.init_reference(model, cands, None, 1e-3, 20)
    res = _core.learning.reference_em(model, cands, None, 15, float("-inf"), 0.0)
    h = np.asarray(res["history"])
    assert len(h) == 16 and res["n_iter"] == 15
    assert np.all(np.diff(h) >= -1e-8 * np.abs(h[:-1]))
    for w0, w in zip(res["weight_history"][0], res["weights"]):
        np.testing.assert_allclose(w0, 1.0 / len(w0))  # initialised to 1/|O|
        assert np.isfinite(w).all() and abs(sum(w) - 1) < 1e-12


@settings(max_examples=25, deadline=None)
@given(
    L=st.integers(1, 5),
    n_cand=st.lists(st.integers(1, 4), min_size=5, max_size=5),
    T=st.integers(6, 25),
    D=st.integers(1, 4),
    K=st.integers(1, 4),
    cov=st.sampled_from(["diag", "full"]),
    scale=st.sampled_from([1e-3, 1.0, 1e3]),
    seed=st.integers(0, 2**32 - 1),
)
def test_weighted_em_binding_properties(L, n_cand, T, D, K, cov, scale, seed):
    """Any shapes: weights stay distributions, nothing is NaN, the objective never decreases."""
    rng = np.random.default_rng(seed)
    cands = [[scale * rng.normal(size=(T + l, D)) for _ in range(n_cand[l])] for l in range(L)]
    model = _core.HMMModel(K, D, cov, "left-to-right", 0, True)
    _core.learning.init_reference(model, cands, None, 1e-3, 5)
    res = _core.learning.reference_em(model, cands, None, 8, float("-inf"), 0.0)
    h = np.asarray(res["history"])
    assert np.isfinite(h).all() and np.all(np.diff(h) >= -1e-7 * np.abs(h[:-1]) - 1e-9)
    for l, w in enumerate(res["weights"]):
        assert len(w) == n_cand[l] and np.isfinite(w).all() and abs(sum(w) - 1) < 1e-9
    assert np.isfinite(model.means).all()


def test_weighted_em_binding_rejects_bad_candidates():
    good = [[np.zeros((10, 2)), np.ones((10, 2))]]
    model = _core.HMMModel(3, 2, "diag", "left-to-right", 0, True)
    for bad, match in [
        ([], "candidates"),
        ([[]], r"candidates\[0\]"),
        ([[np.zeros((10, 2)), np.zeros((9, 2))]], "frames"),
        ([[np.zeros((10, 3))]], "columns"),
        ([[np.full((10, 2), np.nan)]], "finite"),
        ([[np.zeros((2, 2))]], "at least"),
        ("x", "candidates"),
    ]:
        with pytest.raises(InvalidArgumentError, match=match):
            _core.learning.reference_em(model, bad)
    with pytest.raises(InvalidArgumentError, match="weights"):
        _core.learning.reference_em(model, good, [[0.7, 0.7]])


def test_weighted_em_with_one_candidate_is_baum_welch(demos):
    seqs = [d.features() for d in demos["raise"]]
    a = _core.HMMModel(5, 6, "diag", "left-to-right", 0, True)
    _core.learning.init_reference(a, [[s] for s in seqs], None, 1e-3, 20)
    b = a.copy()
    res = _core.learning.reference_em(a, [[s] for s in seqs], None, 6, float("-inf"), 0.0)
    hist, n, _ = b.fit(seqs, None, 6, float("-inf"))
    np.testing.assert_allclose(res["history"][:-1], hist, rtol=1e-12)
    np.testing.assert_allclose(a.means, b.means, rtol=1e-10, atol=1e-10)


def test_hmmlearn_agrees_on_one_candidate(demos):
    """A reference point fixed (C3) is plain Baum-Welch: one EM step agrees with hmmlearn's."""
    hmmlearn = pytest.importorskip("hmmlearn.hmm")
    seqs = [d.features() for d in demos["raise"]]
    a = _core.HMMModel(4, 6, "diag", "left-to-right", 0, False)  # hmmlearn has no required end state
    _core.learning.init_reference(a, [[s] for s in seqs], None, 0.0, 5)
    ref = hmmlearn.GaussianHMM(
        4,
        "diag",
        n_iter=3,
        tol=-np.inf,
        params="stmc",
        init_params="",
        min_covar=0.0,
        covars_prior=0.0,
        implementation="scaling",
    )
    ref.startprob_, ref.transmat_, ref.means_, ref.covars_ = a.startprob, a.transmat, a.means, a.covars
    res = _core.learning.reference_em(a, [[s] for s in seqs], None, 3, float("-inf"), 0.0)
    ref.fit(np.vstack(seqs), [len(s) for s in seqs])
    np.testing.assert_allclose(res["history"][:3], ref.monitor_.history, rtol=1e-9)
    np.testing.assert_allclose(a.means, ref.means_, rtol=1e-6, atol=1e-6)


# ---- selection, generation, recognition ----------------------------------------------------------------------
@pytest.mark.parametrize("kind,expected", [("on", "C1"), ("closer", "C2"), ("raise", "C3")])
def test_finds_the_frame_type_and_the_landmark(demos, kind, expected):
    m = ReferencePointHMM(**FAST).fit(demos[kind])
    assert m.frame_type_ == expected, m.type_scores_
    assert set(m.type_scores_) == {"C1", "C2", "C3", "C4"}
    assert m.n_states_ in (4, 6) and set(m.cv_scores_) == {4, 6}
    if expected in ("C1", "C2"):
        assert m.landmarks_ == [d.landmark for d in demos[kind]]
        assert all(w.max() > 0.99 for w in m.reference_weights_)
    else:
        assert m.landmarks_ == [None] * len(demos[kind])
    h = m.history_["log_likelihood"]
    assert all(b >= a - 1e-9 for a, b in zip(h, h[1:]))


def test_generation_starts_at_the_trajector_and_ends_where_the_motion_says(demos):
    m = ReferencePointHMM(**FAST).fit(demos["on"])
    rng = np.random.default_rng(99)
    for _ in range(5):
        d = make_demo("on", rng)
        g = m.generate(d.scene, d.trajector, d.landmark)
        np.testing.assert_allclose(g[0], d.scene.objects[d.trajector], atol=1e-6)
        # ends on top of the landmark (+20 px) wherever the objects are, within a few pixels
        assert np.linalg.norm(g[-1] - (d.scene.objects[d.landmark] + [0, 20])) < 8.0
        # and scores the true landmark above the others
        scores = dict(m.score_references(d))
        assert max(scores, key=scores.get) == d.landmark
        assert abs(m.score(d, d.landmark) - scores[d.landmark]) < 1e-9


def test_recognizer_ranks_label_and_landmark(demos):
    train = [d for k in demos for d in demos[k]]
    r = MotionRecognizer(**FAST).fit(train)
    assert r.labels_ == ["closer", "on", "raise"]
    rng = np.random.default_rng(5)
    hits = total = 0
    for kind in ("on", "closer", "raise"):
        for _ in range(4):
            d = make_demo(kind, rng)
            ranked = r.recognize(d)
            assert ranked == sorted(ranked, key=lambda t: -t[2])
            assert len(r.recognize(d, top_k=2)) == 2
            hits += ranked[0][:2] == (d.label, d.landmark)
            total += 1
    assert hits >= total - 1


def _at_rate(d, factor: int):
    """The same demonstration sampled ``factor`` times as often (linear interpolation, dt / factor)."""
    T = d.n_frames
    t = np.linspace(0.0, 1.0, T)
    u = np.linspace(0.0, 1.0, factor * (T - 1) + 1)
    p = np.stack([np.interp(u, t, d.positions[:, j]) for j in range(d.dim)], axis=1)
    return Demonstration(p, d.scene, d.trajector, dt=d.dt / factor, label=d.label, landmark=d.landmark)


def test_demonstrations_with_their_own_sampling_periods(demos):
    """Real recordings differ in rate (issue 20): each demonstration's features use its own dt, and a model
    learned from a mix recognises as one learned at a single rate; it generates at the median period."""
    mixed = [_at_rate(d, 2) if i % 2 else d for k in demos for i, d in enumerate(demos[k])]
    assert len({d.dt for d in mixed}) == 2
    r = MotionRecognizer(**FAST).fit(mixed)
    assert r.labels_ == ["closer", "on", "raise"]
    for label, m in r.models_.items():
        own = [d.dt for d in mixed if d.label == label]
        assert m.dt_ == pytest.approx(float(np.median(own)), rel=0, abs=0)
    rng = np.random.default_rng(5)
    hits = total = 0
    for kind in ("on", "closer", "raise"):
        for j in range(4):
            d = make_demo(kind, rng)
            d = _at_rate(d, 2) if j % 2 else d  # test recordings at either rate too
            hits += r.recognize(d)[0][:2] == (d.label, d.landmark)
            total += 1
    assert hits >= total - 1
    # one rate: the model (and its bytes) as before
    one = ReferencePointHMM(**FAST).fit(demos["on"])
    assert one.dt_ == demos["on"][0].dt


def test_save_load_round_trip(tmp_path, demos):
    m = ReferencePointHMM(**FAST).fit(demos["closer"])
    p = tmp_path / "closer.json"
    m.save(p)
    doc = json.loads(p.read_text())
    assert doc["format"] == "hmmotion" and doc["metadata"]["reference_point"]["frame_type"] == "C2"
    m2 = ReferencePointHMM.load(p)
    d = demos["closer"][0]
    np.testing.assert_array_equal(
        m.generate(d.scene, d.trajector, d.landmark), m2.generate(d.scene, d.trajector, d.landmark)
    )
    assert m.score(d, d.landmark) == m2.score(d, d.landmark)
    # the same file is an HMM file that the plain GaussianHMM (and the C++ io::load_hmm) read
    assert hmmotion.GaussianHMM.load(p).n_states == m.n_states_
    r = MotionRecognizer(**FAST).fit(demos["closer"] + demos["raise"])
    rp = tmp_path / "rec.json"
    r.save(rp)
    r2 = MotionRecognizer.load(rp)
    assert r.recognize(d) == r2.recognize(d)
    rp.write_text(rp.read_text()[:-40])
    with pytest.raises(ModelFileError):
        MotionRecognizer.load(rp)
    with pytest.raises(ModelFileError, match="reference_point"):
        g = hmmotion.GaussianHMM(3).fit(np.random.default_rng(0).normal(size=(30, 2)))
        g.save(tmp_path / "plain.json")
        ReferencePointHMM.load(tmp_path / "plain.json")


def test_user_defined_frame_type(tmp_path, demos):
    # C1 with its axes turned by 90 degrees: an axis swap with a sign, to which a diagonal-covariance HMM is
    # blind, so this Python-defined type must learn exactly what the builtin C1 learns
    def make(landmark, x0, centre):
        s = -1.0 if x0[0] < landmark[0] else 1.0
        return np.asarray(landmark), np.array([[s, 0.0], [0.0, 1.0]]) @ np.array([[0.0, -1.0], [1.0, 0.0]])

    swapped = FrameType("C1swap", True, make)
    m = ReferencePointHMM(frame_types=[swapped, "C1"], **FAST).fit(demos["on"])
    assert abs(m.type_scores_["C1swap"] - m.type_scores_["C1"]) < 1e-9 * abs(m.type_scores_["C1"])
    c1 = ReferencePointHMM(frame_types=["C1"], **FAST).fit(demos["on"])
    assert m.landmarks_ == c1.landmarks_
    m = ReferencePointHMM(frame_types=[swapped], **FAST).fit(demos["on"])
    m.save(tmp_path / "swap.json")
    with pytest.raises(ModelFileError, match="frame_types"):
        ReferencePointHMM.load(tmp_path / "swap.json")
    m2 = ReferencePointHMM.load(tmp_path / "swap.json", frame_types=[swapped])
    d = demos["on"][1]
    assert m2.score(d, d.landmark) == m.score(d, d.landmark)
    assert abs(m.score(d, d.landmark) - c1.score(d, d.landmark)) < 1e-6 * abs(c1.score(d, d.landmark))
    bad = FrameType("bad", False, lambda l, x0, c: (x0, np.eye(2) * 2))
    with pytest.raises(InvalidArgumentError, match="bad"):
        ReferencePointHMM(frame_types=[bad], **FAST).fit(demos["on"])


def test_3d_demonstrations():
    rng = np.random.default_rng(3)
    demos = []
    for _ in range(6):
        objs = rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 0.1], size=(3, 3))
        x0 = objs[0]
        goal = objs[1] + [0, 0, 0.05]
        s = _smooth(50, rng)[:, None]
        path = x0 + (goal - x0) * s
        path[:, 2] += 0.2 * np.sin(np.pi * s[:, 0])
        path += rng.normal(0, 0.002, path.shape)
        path[0] = x0
        demos.append(Demonstration(path, LandmarkScene(objs), 0, dt=0.02, landmark=1))
    m = ReferencePointHMM(**FAST).fit(demos)
    assert m.frame_type_ in ("C1", "C2") and m.landmarks_ == [1] * 6
    g = m.generate(demos[0].scene, 0, 1)
    assert g.shape[1] == 3 and np.linalg.norm(g[-1] - (demos[0].scene.objects[1] + [0, 0, 0.05])) < 0.02


def test_bad_input_gives_named_errors(demos):
    d = demos["on"][0]
    with pytest.raises(InvalidArgumentError, match="positions"):
        Demonstration(np.full((10, 2), np.nan), d.scene, 0)
    with pytest.raises(InvalidArgumentError, match="positions"):
        Demonstration(np.zeros((10, 3)), d.scene, 0)
    with pytest.raises(InvalidArgumentError, match="trajector"):
        Demonstration(d.positions, d.scene, 7)
    with pytest.raises(InvalidArgumentError, match="objects"):
        LandmarkScene(np.zeros((3, 4)))
    with pytest.raises(InvalidArgumentError, match="centre"):
        LandmarkScene(np.zeros((3, 2)), centre=[np.nan, 0])
    lonely = Demonstration(d.positions, LandmarkScene(d.scene.objects[[d.trajector]]), 0)
    with pytest.raises(InvalidArgumentError, match=r"demos\[1\].scene"):
        ReferencePointHMM(frame_types=["C1"], **FAST).fit([d, lonely])
    m = ReferencePointHMM(**FAST).fit([demos["raise"][0], lonely, demos["raise"][1]])  # default: C1/C2 skipped
    assert set(m.type_scores_) == {"C3", "C4"}
    with pytest.raises(InvalidArgumentError, match=r"demos\[1\]"):
        ReferencePointHMM(**FAST).fit([d, Demonstration(np.zeros((20, 3)), LandmarkScene(np.zeros((2, 3))), 0)])
    with pytest.raises(InvalidArgumentError, match="frame_types"):  # checked by fit (scikit-learn's rule)
        ReferencePointHMM(frame_types=["C7"]).fit(demos["on"])
    with pytest.raises(InvalidArgumentError, match="n_states"):
        ReferencePointHMM(n_states=(500,)).fit(demos["on"])
    with pytest.raises(InvalidArgumentError, match="demos"):
        ReferencePointHMM().fit([])
    m = ReferencePointHMM(**FAST).fit(demos["on"])
    with pytest.raises(InvalidArgumentError, match="reference"):
        m.generate(d.scene, d.trajector)
    with pytest.raises(InvalidArgumentError, match="reference"):
        m.generate(d.scene, d.trajector, d.trajector)
    with pytest.raises(InvalidArgumentError, match="scene"):
        m.generate(np.zeros((3, 3)), 0, 1)
    with pytest.raises(InvalidArgumentError, match="fit"):
        ReferencePointHMM().generate(d.scene, 0, 1)


def test_cli_learn_recognize_generate(tmp_path, demos, capsys):
    from hmmotion import cli
    from hmmotion.scenes import load_demonstrations, save_demonstrations

    train = demos["on"] + demos["raise"]
    save_demonstrations(tmp_path / "train.json", train)
    back = load_demonstrations(tmp_path / "train.json")
    assert len(back) == len(train) and np.array_equal(back[3].positions, train[3].positions)
    assert back[3].label == "on" and back[3].landmark == train[3].landmark
    rng = np.random.default_rng(11)
    test = [make_demo("on", rng) for _ in range(3)] + [make_demo("raise", rng) for _ in range(3)]
    save_demonstrations(tmp_path / "test.json", test)
    assert (
        cli.main(["learn", str(tmp_path / "train.json"), "--out", str(tmp_path / "m.json"), "--states", "4", "6"]) == 0
    )
    out = capsys.readouterr().out
    assert "on: frame C1" in out and "raise: frame C3" in out and "landmark = annotated in 7/7" in out
    assert cli.main(["recognize", str(tmp_path / "m.json"), str(tmp_path / "test.json")]) == 0
    out = capsys.readouterr().out
    right = int(out.split("(label, reference) correct: ")[1].split("/")[0])
    assert right >= 5, out
    d = test[0]
    objs = ";".join(f"{x},{y}" for x, y in d.scene.objects)
    assert (
        cli.main(
            [
                "generate",
                str(tmp_path / "m.json"),
                "--label",
                "on",
                "--objects",
                objs,
                "--trajector",
                str(d.trajector),
                "--reference",
                str(d.landmark),
                "--out",
                str(tmp_path / "g.csv"),
            ]
        )
        == 0
    )
    g = np.loadtxt(tmp_path / "g.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(g[0], d.scene.objects[d.trajector], atol=1e-6)
    assert (
        cli.main(
            ["generate", str(tmp_path / "m.json"), "--label", "on", "--objects", objs, "--trajector", str(d.trajector)]
        )
        == 2
    )  # no reference for a C1 motion: a named error, exit code 2
    assert "reference" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text(
        '{"format": "hmmotion", "type": "demonstrations", "version": 1, '
        '"demonstrations": [{"positions": [[1, 2]], "objects": [[1, 2]], "trajector": 0}]}'
    )
    assert cli.main(["recognize", str(tmp_path / "m.json"), str(tmp_path / "bad.json")]) == 2
    assert "demonstrations[0]" in capsys.readouterr().err


def test_cpp_demo_learns_the_same_frame_types(tmp_path, demos):
    """The standalone C++ demo (no Python) reads the same demonstrations file and picks the same frame types."""
    import os
    import subprocess
    from pathlib import Path

    from hmmotion.scenes import save_demonstrations

    build = os.environ.get("HMMOTION_BUILD_DIR")
    if not build:
        pytest.skip("HMMOTION_BUILD_DIR not set (tools/test.sh sets it to the CMake build with the demos)")
    exe = Path(build) / "hmmotion_reference_learn"
    assert exe.exists(), f"{exe} was not built"
    save_demonstrations(tmp_path / "d.json", [d for k in demos for d in demos[k]])
    out = subprocess.run(
        [str(exe), "--states", "6", str(tmp_path / "d.json")], capture_output=True, text=True, timeout=120, check=True
    ).stdout
    chosen = dict(zip(["closer", "on", "raise"], [l.split(": ")[-1] for l in out.splitlines() if "chosen" in l]))
    py = {k: ReferencePointHMM(n_states=6, n_iter=30).fit(demos[k]).frame_type_ for k in demos}
    assert chosen == py == {"on": "C1", "closer": "C2", "raise": "C3"}, out
    assert "landmark = annotated in 7/7" in out
    bad = subprocess.run([str(exe), str(tmp_path / "missing.json")], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and "missing.json" in bad.stderr


def test_cli_verbs_writes_demonstration_sets(tmp_path, capsys):
    from hmmotion import cli
    from hmmotion.scenes import load_demonstrations

    assert cli.main(["verbs", "--set", "RB-2", "--seed", "3", "--out", str(tmp_path / "rb.json")]) == 0
    demos = load_demonstrations(tmp_path / "rb.json")
    assert len(demos) == 14 and {d.label for d in demos} == {
        "place-on",
        "jump-over",
        "move-closer",
        "move-away",
        "raise",
        "put-down",
        "rotate",
    }
    assert all(d.meta == {} for d in demos)  # meta is not part of the file
    assert cli.main(["verbs", "--set", "XY-3", "--out", str(tmp_path / "x.json")]) == 2
    assert "--set" in capsys.readouterr().err
