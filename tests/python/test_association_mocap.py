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
