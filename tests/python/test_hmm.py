"""GaussianHMM: agreement with hmmlearn, the hmmlearn-style API, validation, files, partial observation."""

import json
import warnings

import numpy as np
import pytest

from hmmotion import GaussianHMM, InvalidArgumentError, ModelFileError

hl = pytest.importorskip("hmmlearn.hmm")


def _data(rng, n=5, d=3, lo=40, hi=70):
    """Sequences drifting through a few regimes (so an HMM has structure to find)."""
    seqs = []
    for _ in range(n):
        t = int(rng.integers(lo, hi))
        base = np.repeat(rng.normal(size=(4, d)) * 3, int(np.ceil(t / 4)), axis=0)[:t]
        seqs.append(base + rng.normal(size=(t, d)))
    return seqs


def _random_params(rng, k, d, cov, mask=None):
    a = rng.uniform(0.2, 1.0, size=(k, k))
    if mask is not None:
        a = a * mask
    a /= a.sum(axis=1, keepdims=True)
    pi = rng.uniform(0.2, 1.0, size=k)
    if mask is not None:
        pi = np.eye(k)[0]
    pi /= pi.sum()
    means = rng.normal(size=(k, d)) * 3
    if cov == "diag":
        covars = rng.uniform(0.5, 2.0, size=(k, d))
    else:
        covars = np.stack([(lambda m: m @ m.T + 0.5 * np.eye(d))(rng.normal(size=(d, d)) * 0.5) for _ in range(k)])
    return pi, a, means, covars


def _hmmlearn_fit(k, cov, n_iter, params, seqs):
    """hmmlearn's scaled Baum-Welch from the given (startprob, transmat, means, covars), exactly n_iter
    iterations, no priors: the reference our fits are compared with."""
    ref = hl.GaussianHMM(
        k,
        covariance_type=cov,
        n_iter=n_iter,
        tol=-np.inf,
        init_params="",
        params="stmc",
        implementation="scaling",
        covars_prior=0.0,
        min_covar=0.0,
    )
    ref.startprob_, ref.transmat_, ref.means_, ref.covars_ = params
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref.fit(np.concatenate(seqs), [len(s) for s in seqs])
    return ref


@pytest.mark.parametrize("cov", ["diag", "full"])
@pytest.mark.parametrize("topology", ["ergodic", "left-to-right"])
def test_baum_welch_matches_hmmlearn(rng, cov, topology):
    k, d = 4, 3
    seqs = _data(rng, d=d)
    mask = None if topology == "ergodic" else np.triu(np.ones((k, k))) - np.triu(np.ones((k, k)), 2)
    pi, a, means, covars = _random_params(rng, k, d, cov, mask)
    ours = GaussianHMM(
        k, topology=topology, covariance_type=cov, init="given", n_iter=10, tol=0.0, var_floor=0.0, require_end=False
    )
    ours.means_ = means
    ours.startprob_, ours.transmat_, ours.covars_ = pi, a, covars
    ours.fit(seqs)
    ref = _hmmlearn_fit(k, cov, 10, (pi, a, means, covars), seqs)
    np.testing.assert_allclose(ours.monitor_.history, ref.monitor_.history, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(ours.startprob_, ref.startprob_, atol=1e-6)
    np.testing.assert_allclose(ours.transmat_, ref.transmat_, atol=1e-6)
    np.testing.assert_allclose(ours.means_, ref.means_, atol=1e-6)
    np.testing.assert_allclose(ours.covars_, ref.covars_ if cov == "full" else ref._covars_, atol=1e-6)
    # inference after training agrees too
    X = np.concatenate(seqs)
    L = [len(s) for s in seqs]
    assert ours.score(X, L) == pytest.approx(ref.score(X, L), abs=1e-6)
    lp, path = ours.decode(seqs[0])
    rlp, rpath = ref.decode(seqs[0])
    assert lp == pytest.approx(rlp, abs=1e-6)
    np.testing.assert_array_equal(path, rpath)
    np.testing.assert_allclose(ours.predict_proba(seqs[1]), ref.predict_proba(seqs[1]), atol=1e-8)


@pytest.mark.parametrize("cov", ["diag", "full"])
def test_baum_welch_matches_hmmlearn_on_lasa_with_18_states(cov):
    # the benchmark's setting: 18-state left-to-right (the vectorised banded passes, whole rows of states in
    # registers), LASA features, the same initial parameters, 20 iterations
    from threadpoolctl import threadpool_limits

    from hmmotion.datasets import lasa_features, load_lasa

    with threadpool_limits(1):  # hmmlearn's full-covariance densities on one BLAS thread (seconds otherwise)
        _lasa_18_states(cov, lasa_features, load_lasa)


def _lasa_18_states(cov, lasa_features, load_lasa):
    X = lasa_features(load_lasa("GShape")["GShape"], n_frames=100)
    start = GaussianHMM(18, covariance_type=cov, n_iter=0).fit(X)
    ours = GaussianHMM(
        18, covariance_type=cov, init="given", n_iter=20, tol=float("-inf"), var_floor=0.0, require_end=False
    )  # hmmlearn has no end state
    ours.means_ = start.means_
    ours.startprob_, ours.transmat_, ours.covars_ = start.startprob_, start.transmat_, start.covars_
    ours.fit(X)
    ref = _hmmlearn_fit(18, cov, 20, (start.startprob_, start.transmat_, start.means_, start.covars_), X)
    np.testing.assert_allclose(ours.monitor_.history, ref.monitor_.history, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(ours.transmat_, ref.transmat_, atol=1e-6)
    np.testing.assert_allclose(ours.means_, ref.means_, atol=1e-6)
    # scoring (the banded log-domain forward) against hmmlearn's log-domain forward, on a training demo and on
    # another shape's demo (alphas spanning thousands of nats in a frame)
    ref_log = hl.GaussianHMM(18, covariance_type=cov, implementation="log", init_params="")
    ref_log.startprob_, ref_log.transmat_, ref_log.means_ = ours.startprob_, ours.transmat_, ours.means_
    ref_log.covars_ = ours.covars_
    other = lasa_features(load_lasa("Angle")["Angle"], n_frames=100)[0]
    for x in (X[0], other):
        assert ours.score(x) == pytest.approx(ref_log.score(x), rel=1e-9)


def test_training_e_step_is_exact_on_other_shapes_demos():
    # the E-step's log-likelihood (the first history entry of a fit from given parameters) of one LASA shape's
    # model on every other shape's demos equals the exact log-domain score: the lockstep scaled pass (four demos
    # per pass) must notice the sequences whose scaled probabilities would drop the path that matters (up to
    # 1.8e4 nats off before) and re-run them in the log domain
    from hmmotion.datasets import lasa_features, lasa_shape_names, load_lasa

    data = load_lasa()
    names = list(lasa_shape_names())[::5]  # 6 shapes: 30 ordered pairs
    feats = {n: lasa_features(data[n], n_frames=100) for n in names}
    for a in names:
        trained = GaussianHMM(18, n_iter=10).fit(feats[a])
        for b in names:
            m = GaussianHMM(18, init="given", n_iter=1, tol=float("-inf"))
            m.means_, m.covars_ = trained.means_, trained.covars_
            m.startprob_, m.transmat_ = trained.startprob_, trained.transmat_
            m.fit(feats[b])
            exact = float(np.sum(trained.score_many(feats[b])))
            assert m.monitor_.history[0] == pytest.approx(exact, rel=1e-9, abs=1e-6), (a, b)


def test_log_likelihood_history_never_decreases(rng):
    seqs = _data(rng, n=6, d=2)
    for cov in ("diag", "full"):
        m = GaussianHMM(6, covariance_type=cov, n_iter=50, tol=0.0).fit(seqs, weights=rng.uniform(0.1, 2, 6))
        h = np.array(m.monitor_.history)
        assert np.all(np.diff(h) >= -1e-9 * np.abs(h[:-1]))


def test_fit_with_lengths_equals_fit_with_a_list(rng):
    seqs = _data(rng)
    a = GaussianHMM(5, n_iter=5).fit(seqs)
    b = GaussianHMM(5, n_iter=5).fit(np.concatenate(seqs), [len(s) for s in seqs])
    np.testing.assert_array_equal(a.means_, b.means_)
    np.testing.assert_array_equal(a.transmat_, b.transmat_)


def test_api_shapes_and_sampling(rng):
    seqs = _data(rng, d=2)
    m = GaussianHMM(4, covariance_type="full", n_iter=20).fit(seqs)
    assert m.startprob_.shape == (4,) and m.transmat_.shape == (4, 4)
    assert m.means_.shape == (4, 2) and m.covars_.shape == (4, 2, 2)
    assert m.durations_.shape == (4,) and np.all(m.durations_ >= 1)
    ll, post = m.score_samples(seqs[0])
    assert post.shape == (len(seqs[0]), 4)
    np.testing.assert_allclose(post.sum(axis=1), 1.0)
    assert ll == pytest.approx(m.score(seqs[0]))
    states = m.predict(seqs[0])
    assert states.shape == (len(seqs[0]),) and states[0] == 0 and states[-1] == 3
    assert np.all(np.diff(states) >= 0)  # left-to-right
    X, Z = m.sample(200, random_state=3)
    X2, Z2 = m.sample(200, random_state=3)
    assert X.shape == (200, 2) and np.array_equal(X, X2) and np.array_equal(Z, Z2)
    lp_map, _ = m.decode(seqs[0], algorithm="map")
    assert lp_map == pytest.approx(m.score(seqs[0]))
    stay = np.diag(m.transmat_)
    np.testing.assert_allclose(m.expected_state_durations()[:-1], 1 / (1 - stay[:-1]))
    assert stay[-1] == 1.0 and m.expected_state_durations()[-1] == 1e300  # absorbing end state, reported finite


def test_getters_and_setters_are_symmetric_and_validate(rng):
    m = GaussianHMM(3, covariance_type="diag", n_iter=5).fit(_data(rng, d=2))
    for name in ("startprob_", "transmat_", "means_", "covars_"):
        value = getattr(m, name)
        setattr(m, name, value)  # a getter's output is a valid setter input
        np.testing.assert_array_equal(getattr(m, name), value)
    bad_rows = m.transmat_.copy()
    bad_rows[0] = [0.5, 0.1, 0.1]
    with pytest.raises(InvalidArgumentError, match=r"transmat_\[0\]"):
        m.transmat_ = bad_rows
    with pytest.raises(InvalidArgumentError, match="topology forbids"):
        t = m.transmat_.copy()
        t[2] = [0.5, 0.0, 0.5]  # 2 -> 0 is not allowed left-to-right
        m.transmat_ = t
    with pytest.raises(InvalidArgumentError, match="covars_"):
        m.covars_ = -np.ones((3, 2))
    with pytest.raises(InvalidArgumentError, match="covars_"):
        m.covars_ = np.ones((3, 2, 2))  # full shape on a diag model
    with pytest.raises(InvalidArgumentError, match="means_"):
        m.means_ = np.ones((2, 2))
    with pytest.raises(InvalidArgumentError, match="startprob_"):
        m.startprob_ = [0.5, 0.5, 0.0]  # left-to-right starts in state 0
    # the model is unchanged by the refused values
    m.score(_data(rng, n=1, d=2)[0])


@pytest.mark.parametrize(
    "bad, match",
    [
        ([], "X: expected at least one sequence"),
        ([np.ones((10, 2)), np.ones((10, 3))], r"X\[1\]: expected 2 columns"),
        ([np.full((10, 2), np.nan)], "finite"),
        ([np.ones(10)], "2-D"),
        ([np.ones((2, 2))], "shorter than the 5 frames"),
        ("abc", "list of 2-D arrays"),
    ],
)
def test_bad_training_input(bad, match):
    with pytest.raises(InvalidArgumentError, match=match):
        GaussianHMM(5).fit(bad)


@pytest.mark.parametrize(
    "kwargs, arg",
    [
        (dict(n_states=0), "n_states"),
        (dict(covariance_type="spherical"), "covariance_type"),
        (dict(topology="star"), "topology"),
        (dict(init="kmeans++"), "init"),
        (dict(n_init=0), "n_init"),
        (dict(init="htk", n_init=3), "n_init"),
        (dict(tol=float("nan")), "tol"),
        (dict(var_floor=-1.0), "var_floor"),
        (dict(params="stmx"), "params"),
        (dict(n_iter=1.5), "n_iter"),
        (dict(random_state="seed"), "random_state"),
        (dict(topology=np.ones((2, 2))), "topology"),
    ],
)
def test_bad_options_name_the_argument(kwargs, arg):
    # parameters are stored unchanged by __init__ (scikit-learn's convention) and checked by fit
    kw = dict(n_states=3)
    kw.update(kwargs)
    m = GaussianHMM(**kw)
    assert m.get_params()[next(iter(kwargs))] is kwargs[next(iter(kwargs))]
    with pytest.raises(ValueError, match=arg):
        m.fit([np.ones((10, 2))])


def test_scoring_errors_and_unfitted_model(rng):
    with pytest.raises(InvalidArgumentError, match="not fitted"):
        GaussianHMM(3).score(np.ones((5, 2)))
    m = GaussianHMM(3, n_iter=3).fit(_data(rng, d=2))
    with pytest.raises(InvalidArgumentError, match="expected 2 columns"):
        m.score(np.ones((5, 3)))
    with pytest.raises(InvalidArgumentError, match="lengths"):
        m.score(np.ones((10, 2)), lengths=[3, 3])
    with pytest.raises(InvalidArgumentError, match="dims"):
        m.score(np.ones((10, 1)), dims=[5])


def test_weights_validate(rng):
    seqs = _data(rng, n=3)
    with pytest.raises(InvalidArgumentError, match="weights"):
        GaussianHMM(3).fit(seqs, weights=[1.0, -1.0, 1.0])
    with pytest.raises(InvalidArgumentError, match="weights"):
        GaussianHMM(3).fit(seqs, weights=[1.0, 1.0])


def test_save_load_round_trip_is_exact_and_plain_json(tmp_path, rng):
    seqs = _data(rng, d=3)
    for cov in ("diag", "full"):
        m = GaussianHMM(4, covariance_type=cov, topology="left-to-right", skip=1, n_iter=10).fit(seqs)
        p = tmp_path / f"m_{cov}.json"
        m.save(p)
        doc = json.loads(p.read_text())  # readable by any JSON reader
        assert doc["format"] == "hmmotion" and doc["version"] == 1 and doc["type"] == "GaussianHMM"
        np.testing.assert_array_equal(np.array(doc["model"]["means"]), m.means_)
        m2 = GaussianHMM.load(p)
        for name in ("startprob_", "transmat_", "means_", "covars_", "durations_"):
            np.testing.assert_array_equal(getattr(m2, name), getattr(m, name))
        assert m2.skip == 1 and m2.covariance_type == cov
        assert m2.score(seqs[0]) == m.score(seqs[0])
        assert m2.monitor_.history == m.monitor_.history
        assert not list(tmp_path.glob("*.tmp-*"))


def test_bad_model_files(tmp_path, rng):
    m = GaussianHMM(3, n_iter=3).fit(_data(rng, d=2))
    p = tmp_path / "m.json"
    m.save(p)
    text = p.read_text()
    (tmp_path / "trunc.json").write_text(text[: len(text) // 2])
    with pytest.raises(ModelFileError, match="not valid JSON"):
        GaussianHMM.load(tmp_path / "trunc.json")
    with pytest.raises(ModelFileError, match="does it exist"):
        GaussianHMM.load(tmp_path / "missing.json")
    doc = json.loads(text)
    doc["model"]["transmat"][0][0] = 5.0
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match="transmat_"):
        GaussianHMM.load(tmp_path / "bad.json")
    doc = json.loads(text)
    doc["version"] = 2
    (tmp_path / "newer.json").write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match="newer"):
        GaussianHMM.load(tmp_path / "newer.json")


def test_partial_observation_scores_with_marginal_gaussians(rng):
    seqs = _data(rng, d=3)
    for cov in ("diag", "full"):
        m = GaussianHMM(4, covariance_type=cov, n_iter=10).fit(seqs)
        x = seqs[0][:, [2, 0]]
        # reference: a model whose parameters are the marginals, set by hand
        ref = GaussianHMM(4, covariance_type=cov, init="given")
        ref.means_ = m.means_[:, [2, 0]]
        ref.startprob_, ref.transmat_ = m.startprob_, m.transmat_
        ref.covars_ = m.covars_[:, [2, 0]] if cov == "diag" else m.covars_[:, [2, 0]][:, :, [2, 0]]
        assert m.score(x, dims=[2, 0]) == pytest.approx(ref.score(x), rel=1e-12)
        assert m.marginal([2, 0]).score(x) == pytest.approx(ref.score(x), rel=1e-12)


def test_log_and_scaling_algorithms_agree(rng):
    seqs = _data(rng)
    a = GaussianHMM(5, n_iter=10, implementation="scaling").fit(seqs)
    b = GaussianHMM(5, n_iter=10, implementation="log").fit(seqs)
    np.testing.assert_allclose(a.monitor_.history, b.monitor_.history, rtol=1e-10)
    np.testing.assert_allclose(a.means_, b.means_, atol=1e-8)


def test_random_init_is_seeded(rng):
    seqs = _data(rng)
    a = GaussianHMM(4, topology="ergodic", init="random", random_state=7, n_iter=5).fit(seqs)
    b = GaussianHMM(4, topology="ergodic", init="random", random_state=7, n_iter=5).fit(seqs)
    c = GaussianHMM(4, topology="ergodic", init="random", random_state=8, n_iter=5).fit(seqs)
    np.testing.assert_array_equal(a.means_, b.means_)
    assert not np.array_equal(a.means_, c.means_)


def test_long_sequence_no_underflow(rng):
    x = np.cumsum(rng.normal(size=(100_000, 2)), axis=0) * 0.01
    m = GaussianHMM(8, n_iter=3).fit([x])
    assert np.isfinite(m.score(x))
    assert np.isfinite(m.monitor_.history).all()


def test_transition_posteriors_match_hmmlearn_statistics(rng):
    seqs = _data(rng, d=2)
    m = GaussianHMM(4, topology="ergodic", n_iter=5, require_end=False).fit(seqs)
    ll, gamma, xi = m.posteriors(seqs[0])
    ref = hl.GaussianHMM(4, covariance_type="diag", init_params="", implementation="scaling")
    ref.startprob_, ref.transmat_, ref.means_, ref.covars_ = m.startprob_, m.transmat_, m.means_, m.covars_
    ref.n_features = 2
    stats = ref._initialize_sufficient_statistics()
    lattice, rll, post, fwd, bwd = ref._fit_scaling(seqs[0])
    ref._accumulate_sufficient_statistics(stats, seqs[0], lattice, post, fwd, bwd)
    assert ll == pytest.approx(rll, abs=1e-8)
    np.testing.assert_allclose(gamma, post, atol=1e-9)
    np.testing.assert_allclose(xi, stats["trans"], atol=1e-8)
    assert xi.sum() == pytest.approx(len(seqs[0]) - 1)


def test_kernels_parameter_selects_the_implementation_with_the_same_results():
    """GaussianHMM(kernels=...) reaches the core: every choice gives the reference's numbers to rounding."""
    rng = np.random.default_rng(14)
    X = _data(rng, n=4, d=2)
    fitted = {}
    for kernels in ("auto", "reference", "scalar", "avx2"):
        try:
            m = GaussianHMM(n_states=4, n_iter=5, tol=float("-inf"), kernels=kernels).fit(X)
        except InvalidArgumentError as e:  # avx2 on a CPU without AVX2+FMA
            assert kernels == "avx2" and "kernels" in str(e)
            continue
        assert m.get_params()["kernels"] == kernels
        fitted[kernels] = m
    ref = fitted["reference"]
    for kernels, m in fitted.items():
        np.testing.assert_allclose(m.monitor_.history, ref.monitor_.history, rtol=1e-9, err_msg=kernels)
        np.testing.assert_allclose(m.score_many(X), ref.score_many(X), rtol=1e-9, err_msg=kernels)
        ll, gamma, xi = m.posteriors(X[0])
        ll_ref, gamma_ref, xi_ref = ref.posteriors(X[0])
        assert ll == pytest.approx(ll_ref, rel=1e-9)
        np.testing.assert_allclose(gamma, gamma_ref, atol=1e-8, err_msg=kernels)
        assert m.decode(X[0])[0] == pytest.approx(ref.decode(X[0])[0], rel=1e-9)
    # the same fitted model scored with another implementation
    m = fitted["auto"]
    m.set_params(kernels="reference")
    np.testing.assert_allclose(m.score_many(X), fitted["scalar"].score_many(X), rtol=1e-9)


def test_kernels_parameter_is_checked_in_fit_and_not_saved(tmp_path):
    rng = np.random.default_rng(15)
    X = _data(rng, n=3, d=2)
    with pytest.raises(InvalidArgumentError, match="kernels"):
        GaussianHMM(n_states=3, n_iter=2, kernels="sse").fit(X)
    m = GaussianHMM(n_states=3, n_iter=2, kernels="scalar").fit(X)
    m.save(tmp_path / "m.json")
    assert "kernels" not in (tmp_path / "m.json").read_text()
    assert GaussianHMM.load(tmp_path / "m.json").kernels == "auto"


def _three_states_revisited(rng, n=5):
    """Sequences that visit three well-separated states in runs and return to them (an ergodic chain)."""
    return [np.concatenate([rng.normal(m, 0.3, size=(30, 2)) for m in (0, 3, -3, 3, 0)]) for _ in range(n)]


def test_kmeans_initialisation_of_ergodic_models_and_restarts():
    """issue 20: the uniform segmentation ('htk') lands ergodic models in a poor optimum where states recur;
    k-means finds the three states; n_init keeps the restart with the best training log-likelihood."""
    import json

    X = _three_states_revisited(np.random.default_rng(0))
    htk = GaussianHMM(3, topology="ergodic", init="htk", n_iter=50).fit(X)
    km = GaussianHMM(3, topology="ergodic", init="kmeans", random_state=1, n_iter=50).fit(X)
    assert km.monitor_.history[-1] > htk.monitor_.history[-1] + 1000
    np.testing.assert_allclose(np.sort(km.means_[:, 0]), [-3, 0, 3], atol=0.1)
    # "auto" (the default) is k-means for ergodic models and HTK for left-to-right ones, bytes included
    auto = GaussianHMM(3, topology="ergodic", random_state=1, n_iter=50).fit(X)
    assert auto.to_json() == km.to_json()
    ltr = [x[:60] for x in X]
    assert GaussianHMM(3).fit(ltr).to_json() == GaussianHMM(3, init="htk").fit(ltr).to_json()
    assert json.loads(auto.to_json())["metadata"]["hyperparameters"]["init"] == "kmeans"
    assert "n_init" not in json.loads(auto.to_json())["metadata"]["hyperparameters"]
    # restarts: the best training log-likelihood of the runs, reproducible, and recorded in the file
    runs = [GaussianHMM(3, topology="ergodic", init="random", random_state=s, n_iter=20) for s in range(3)]
    best = GaussianHMM(3, topology="ergodic", init="random", random_state=0, n_init=4, n_iter=20).fit(X)
    assert best.monitor_.history[-1] >= runs[0].fit(X).monitor_.history[-1] - 1e-9
    again = GaussianHMM(3, topology="ergodic", init="random", random_state=0, n_init=4, n_iter=20).fit(X)
    assert again.to_json() == best.to_json()
    assert GaussianHMM.from_json(best.to_json()).n_init == 4
    # the classifier passes them to every label's model
    from hmmotion import HMMClassifier

    clf = HMMClassifier(n_states=3, topology="ergodic", n_init=2, random_state=3, n_iter=10, require_end=False)
    clf.fit(X + [x[::-1] + 10 for x in X], ["a"] * 5 + ["b"] * 5)
    assert clf.models_["a"].n_init == 2 and clf.models_["a"].init == "auto"
    assert clf.score(X, ["a"] * 5) == 1.0
