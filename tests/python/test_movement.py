"""The movement library of seed 002 sec. 4.5.2 (python/hmmotion/movement.py, learning/movement_library.hpp)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import hmmotion
from hmmotion import _core
from hmmotion.movement import MovementLibrary


def reaches(n, T=100, seed=0):
    rng = np.random.default_rng(seed)
    out, durations = [], []
    u = np.linspace(0, 1, T)
    sm = u * u * (3 - 2 * u)
    for _ in range(n):
        s, e = rng.normal(size=3), 2 + rng.normal(size=3)
        y = s + sm[:, None] * (e - s)
        y[:, 2] += (0.5 + rng.uniform()) * np.sin(np.pi * u)
        out.append(y + 0.01 * rng.normal(size=y.shape))
        durations.append(1 + rng.uniform())
    return out, np.array(durations)


@pytest.mark.parametrize("through_ends", [False, True])
def test_examples_are_reproduced_and_ends_exact(through_ends):
    X, T = reaches(30)
    lib = MovementLibrary(n_basis=20, through_ends=through_ends, support_widening=2.0).fit(X, durations=T)
    for i, q in enumerate(lib.queries_):
        r = lib.query(q)
        assert np.abs(r["coef"] - lib.library_.coefficients[i]).max() < 1e-9
        if through_ends:
            assert np.array_equal(q[:3], X[i][0]) and np.array_equal(q[3:6], X[i][-1])
    rng = np.random.default_rng(1)
    for _ in range(20):
        s, e = rng.normal(size=3), 2 + rng.normal(size=3)
        y = lib.generate(s, e, 1.5, n_samples=77)
        assert y.shape == (77, 3)
        assert np.abs(y[0] - s).max() < 1e-9 and np.abs(y[-1] - e).max() < 1e-9


def test_one_example_returns_it_and_the_fit_matches_numpy():
    X, T = reaches(1, T=60)
    lib = MovementLibrary(n_basis=10).fit(X, durations=T)
    y = lib.generate_query(lib.queries_[0], 60)
    # the example's own least-squares spline, by numpy
    t = np.linspace(0, 1, 60)
    A = _core.trajectory.bspline_basis(10, t)
    coef, *_ = np.linalg.lstsq(A, X[0], rcond=None)
    assert np.abs(y - A @ coef).max() < 1e-9
    assert np.isinf(lib.bandwidths_[0])


def test_tricube_and_bandwidths_by_hand():
    assert _core.learning.MovementLibrary.tricube(0.5) == 0.669921875
    assert _core.learning.MovementLibrary.tricube(1.0) == 0.0
    coef = [np.zeros((4, 1))] * 3
    Q = np.array([[0.0, 0, 1], [3, 4, 1], [0, 0, 2]])
    lib = _core.learning.MovementLibrary.from_coefficients(coef, Q)
    assert list(lib.bandwidths) == [1.0, 5.0, 1.0]
    assert lib.distance(0, [0, 0, 1.5]) == 0.5


def test_bad_queries_and_libraries_name_the_argument():
    X, T = reaches(5)
    lib = MovementLibrary(n_basis=8).fit(X, durations=T)
    q = lib.queries_[0]
    with pytest.raises(hmmotion.InvalidArgumentError, match="query"):
        lib.query(q[:-1])
    with pytest.raises(hmmotion.InvalidArgumentError, match="query"):
        lib.query(np.where(np.arange(7) == 2, np.nan, q))
    with pytest.raises(hmmotion.InvalidArgumentError, match="query.*T > 0"):
        lib.query(np.where(np.arange(7) == 6, 0.0, q))
    with pytest.raises(hmmotion.InvalidArgumentError, match="query.*support"):
        lib.query(q + np.r_[1e3 * np.ones(6), 0])
    with pytest.raises(hmmotion.InvalidArgumentError, match="X"):
        MovementLibrary().fit([])
    with pytest.raises(hmmotion.InvalidArgumentError, match="n_basis"):
        MovementLibrary(n_basis=3).fit(X)
    with pytest.raises(hmmotion.InvalidArgumentError, match="support_widening"):
        MovementLibrary(support_widening=0.5).fit(X)
    with pytest.raises(hmmotion.InvalidArgumentError, match="durations"):
        MovementLibrary(n_basis=8).fit(X, durations=[1.0])
    with pytest.raises(hmmotion.NotFittedError):
        MovementLibrary().generate([0, 0, 0], [1, 1, 1], 1.0)


def test_cross_validation_and_estimator_protocol(tmp_path):
    X, T = reaches(6, T=120)
    lib = MovementLibrary(n_basis="cv", cv_candidates=[5, 8, 12, 20]).fit(X, durations=T)
    assert lib.n_basis_ in (5, 8, 12, 20)
    assert lib.cv_error_[lib.n_basis_] == min(lib.cv_error_.values())
    assert hmmotion._base.clone(lib).get_params() == lib.get_params()
    path = tmp_path / "lib.json"
    lib.save(path)
    back = MovementLibrary.load(path)
    assert back.get_params() == lib.get_params()
    q = lib.queries_[2]
    assert np.array_equal(back.query(q)["coef"], lib.query(q)["coef"])
    path.write_text("{}")
    with pytest.raises(hmmotion.ModelFileError):
        MovementLibrary.load(path)


def test_user_query_features():
    X, T = reaches(2)
    bump = np.sin(np.linspace(0, np.pi, 100))
    bump[[0, -1]] = 0.0
    X = [X[0], X[0] + bump[:, None] * [0, 0, 1]]
    T = np.array([1.0, 1.0])
    with pytest.raises(hmmotion.InvalidArgumentError, match="same query"):
        MovementLibrary(n_basis=8, through_ends=True).fit(X, durations=T)
    lib = MovementLibrary(n_basis=8, through_ends=True).fit(X, durations=T, features=[[0.0], [1.0]])
    y1 = lib.generate(X[1][0], X[1][-1], 1.0, features=[1.0], n_samples=100)
    assert np.abs(y1 - lib.generate_query(lib.queries_[1], 100)).max() == 0


def test_queries_from_threads_agree():
    X, T = reaches(30)
    lib = MovementLibrary(n_basis=20, support_widening=2.0).fit(X, durations=T)
    rng = np.random.default_rng(3)
    qs = [lib.queries_[k % 30] + np.r_[0.3 * rng.normal(size=6), 0] for k in range(40)]
    ref = [lib.query(q)["coef"] for q in qs]
    out = [None] * 4

    def work(t):
        out[t] = [lib.query(q)["coef"] for q in qs]

    th = [threading.Thread(target=work, args=(t,)) for t in range(4)]
    for x in th:
        x.start()
    for x in th:
        x.join()
    for o in out:
        assert all(np.array_equal(a, b) for a, b in zip(o, ref))


def test_lasa_experiment_quick(tmp_path):
    pytest.importorskip("movement_primitives")
    pytest.importorskip("gmr")
    from hmmotion.experiments import movement_library

    assert movement_library.main(["--out", str(tmp_path), "--quick"]) == 0
    text = (tmp_path / "movement_library.md").read_text()
    for m in movement_library.METHODS:
        assert m in text
    png = tmp_path / "movement_library_figures" / "lasa_movement_library.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    from figures import check_png

    check_png(png)


def test_path_adaptation_moves_an_arc_to_new_ends(tmp_path):
    from hmmotion.movement import PathAdaptation

    def arc(a, b, h, T):
        a, b = np.asarray(a, float), np.asarray(b, float)
        u = b - a
        n = np.array([-u[1], u[0]])
        t = np.linspace(0, 1, T)[:, None]
        return a + t * u + h * np.sin(np.pi * t) * n

    pa = PathAdaptation(n_samples=101).fit([arc([0, 0], [10, 0], 0.2, 101), arc([5, 5], [5, 25], 0.2, 201)])
    assert np.abs(pa.difference_[:, 1] - 0.2 * np.sin(np.pi * np.linspace(0, 1, 101))).max() < 1e-9
    got = pa.generate([-3, 1], [-3, -7], 101)
    assert np.abs(got - arc([-3, 1], [-3, -7], 0.2, 101)).max() < 1e-9
    path = tmp_path / "pa.json"
    pa.save(path)
    assert np.array_equal(PathAdaptation.load(path).generate([1, 1], [2, 3], 50), pa.generate([1, 1], [2, 3], 50))
    mj = PathAdaptation(reference="minimum_jerk").fit([arc([0, 0], [1, 0], 0.1, 80)])
    assert mj.difference_.shape == (200, 2)
    with pytest.raises(hmmotion.InvalidArgumentError, match="reference"):
        PathAdaptation(reference="vite").fit([arc([0, 0], [1, 0], 0.1, 80)])
    with pytest.raises(hmmotion.InvalidArgumentError, match="x_end"):
        pa.generate([0, 0], [0, 0], 10)
