"""Seed 003 Experiment 2 on the DeepMimic clips pybullet ships (hmmotion[data]); skipped without pybullet."""

import numpy as np
import pytest

pytest.importorskip("pybullet")
pytest.importorskip("gmr")

from hmmotion.experiments import mocap_association as M  # noqa: E402


def test_clip_loading_and_kinematics_round_trip():
    clips = M.load_clips(["walk"])
    F = clips["walk"]
    assert F.shape[1] == 44 and len(F) > 60
    kin = M.Kinematics()
    try:
        P = kin.parts(F[:5])
        Q = M.joint_vector(F[:5])
        np.testing.assert_allclose(kin.parts(M.frames_from_joints(F[:5], Q)), P, atol=1e-9)
        # wrists and ankles of a standing humanoid: the neck above the ankles
        assert np.all(P[:, 4, 1] > P[:, 2, 1] + 0.5)
    finally:
        kin.close()
    assert M.joint_errors_deg(Q, Q) < 1e-4
    train, held = M.split_blocks(100, 10)
    assert held == [(30, 40), (70, 80)]
    assert train == [(0, 30), (40, 70), (80, 100)]


def test_mocap_association_quick(tmp_path, capsys):
    assert M.main(["--quick", "--out", str(tmp_path)]) == 0
    text = (tmp_path / "mocap_association.md").read_text()
    assert "joint angle error" in text
    assert (tmp_path / "mocap_association_figures" / "association_errors.png").is_file()


def _kick_model_and_punch_block():
    from hmmotion import GaussianHMM, trajectory
    from hmmotion import association as A

    clips = M.load_clips(["kick", "punch"])
    kin = M.Kinematics()
    try:
        data = {n: np.hstack([kin.parts(F, True)[:, 0], M.joint_vector(F)]) for n, F in clips.items()}
    finally:
        kin.close()
    w = trajectory.feature_layout(31, M.DT)["windows"][:2]
    X = data["kick"]
    runs, _ = M.split_blocks(len(X), 10)
    feats = [trajectory.dynamic_features(X[s:e], M.DT, windows=w) for s, e in runs]
    layout = {"static_dim": 31, "windows": w, "dt": M.DT}
    # init="htk": the reproducer needs this model (k-means, the ergodic default since issue 20, gives another one)
    m = GaussianHMM(
        n_states=4, topology="ergodic", covariance_type="full", n_iter=30, var_floor=1e-3, random_state=0, init="htk"
    )
    m.fit(feats, feature_layout=layout)
    dims, f = A._features([m], data["punch"][70:80, :3], [0, 1, 2])
    return m, dims, f


def test_online_and_offline_recognition_agree_on_a_badly_explained_block():
    from hmmotion import association as A

    m, dims, f = _kick_model_and_punch_block()
    on = A.OnlineRecognizer([m], dims)
    for fr in f:
        step = on.push(fr)
    off = A.recognise([m], f[:, :3], [0, 1, 2])  # the static columns of the features are the observation itself
    np.testing.assert_allclose(step["log_complete"], off["log_likelihoods"], rtol=1e-9)
    exact = m.set_params(kernels="reference").score(f, dims=dims)
    np.testing.assert_allclose(off["log_likelihoods"][0], exact, rtol=1e-9)


def test_scaled_forward_matches_the_log_domain_on_a_badly_explained_block():
    """Found by seed 003's online recogniser: the dense scaled forward under-reported log p on this block (-5521
    against the exact -3403) until it detected dropped emissions (docs/notes/hmm.md, "Dropped emissions")."""
    m, dims, f = _kick_model_and_punch_block()
    scaled = m.set_params(implementation="scaling").score(f, dims=dims)
    log = m.set_params(implementation="log").score(f, dims=dims)
    np.testing.assert_allclose(scaled, log, rtol=1e-9)
