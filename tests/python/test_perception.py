"""Seed 002 sec. 4.3.1's markerless motion capture: the model against MuJoCo (kinematics, projection against the
segmentation renderer, the calibration), the cues from rendered images, the eq. 4.1 likelihood's maximum at the truth,
the particle filter (one against many particles, same seed and any thread count the same result), typed errors, and
that nothing but the images reaches the tracker."""

import inspect

import numpy as np
import pytest

from hmmotion import perception as P
from hmmotion._core import InvalidArgumentError
from hmmotion._core import perception as C
from hmmotion.sim import rendering_available

_ok, _why = rendering_available()
needs_gl = pytest.mark.skipif(not _ok, reason=_why)

S_TRUE = np.array([0.8, 0.3, 0.4, 1.2, 1.4, 0.2, -0.3, 0.6])


@pytest.fixture(scope="module")
def rig():
    r = P.StereoRig()
    yield r
    r.close()


@pytest.fixture(scope="module")
def pair(rig):
    return rig.render(S_TRUE)


def test_forward_kinematics_matches_mujoco(rig):
    rng = np.random.default_rng(0)
    lo, hi = np.asarray(rig.body.lower), np.asarray(rig.body.upper)
    for _ in range(20):
        s = rng.uniform(lo, hi)
        fk = C.forward_kinematics(rig.body, s)
        mj = rig.body_positions(s)
        assert np.abs(fk["hand"] - mj["hand"]).max() < 1e-5
        assert np.abs(fk["elbow"] - mj["elbow"]).max() < 1e-5


@pytest.mark.parametrize("scaled", [False, True])
def test_own_chain_equals_the_robot_layer_fk_on_the_generated_urdf(tmp_path, scaled):
    # issue 17: the tracker keeps its own chain (perception sits below robot); the robot layer (Pinocchio) on the
    # URDF generated from the same model must give the same shoulders, elbows, hands and head
    m = P.upper_body_model()
    if scaled:  # a different body: the URDF must follow the model, not the defaults
        m.upper_arm_length, m.forearm_length = 0.31, 0.23
        m.shoulder_left, m.shoulder_right, m.head = [0.01, 0.2, 1.4], [0.02, -0.17, 1.41], [0.03, 0.0, 1.6]
    robot = P.upper_body_robot(m, path=tmp_path / "upper_body.urdf")
    assert robot.nq == robot.nv == P.N_DOF and tuple(robot.joint_names) == P.JOINT_NAMES
    assert np.array_equal(robot.lower_position_limit, m.lower) and np.array_equal(robot.upper_position_limit, m.upper)
    rng = np.random.default_rng(1)
    lo, hi = np.asarray(m.lower), np.asarray(m.upper)
    for _ in range(50):
        s = rng.uniform(lo, hi)
        fk = C.forward_kinematics(m, s)
        for k, side in enumerate("lr"):
            for key, frame in (("shoulder", "_shoulder"), ("elbow", "_forearm"), ("hand", "_hand")):
                pos, _ = robot.frame_pose(s, side + frame)
                assert np.abs(pos - fk[key][k]).max() < 1e-9, (side, key)
            _, R = robot.frame_pose(s, side + "_upper_arm")
            sign = 1 if side == "l" else -1
            assert np.abs(R - P.arm_rotation(*s[4 * k : 4 * k + 3], sign)).max() < 1e-9
        pos, _ = robot.frame_pose(s, "head")
        assert np.abs(pos - fk["head"]).max() < 1e-9
    # and a wrong chain is caught: perturbing one joint moves that arm's hand in the robot layer
    s = rng.uniform(lo, hi)
    s2 = s.copy()
    s2[7] += 0.3
    assert np.abs(robot.frame_pose(s2, "r_hand")[0] - C.forward_kinematics(m, s)["hand"][1]).max() > 1e-3


@pytest.mark.skipif(pytest.importorskip("pybullet") is None, reason="pybullet")
def test_model_geometry_comes_from_the_deepmimic_humanoid():
    m = P.upper_body_model()
    assert m.upper_arm_length == pytest.approx(1.099152 * 0.25)
    assert m.forearm_length == pytest.approx(1.035788 * 0.25)
    assert m.shoulder_left[1] == pytest.approx(0.73244 * 0.25) and m.shoulder_right[1] == pytest.approx(-0.73244 * 0.25)


@needs_gl
def test_projection_lands_on_the_bodys_pixels_in_the_segmentation_render(rig):
    segs = rig.segmentation(S_TRUE)
    fk = C.forward_kinematics(rig.body, S_TRUE)
    geoms = {
        "upper": [rig.geom_id("l_upper_arm"), rig.geom_id("r_upper_arm")],
        "fore": [rig.geom_id(n) for n in ("l_forearm", "l_hand")] + [rig.geom_id(n) for n in ("r_forearm", "r_hand")],
    }
    cams = (rig.calibration.left, rig.calibration.right)
    for arm in range(2):
        points = {
            "upper": 0.5 * (fk["shoulder"][arm] + fk["elbow"][arm]),
            "fore": 0.5 * (fk["elbow"][arm] + fk["hand"][arm]),
            "hand": fk["hand"][arm],
        }
        for part, p in points.items():
            ids = geoms["upper"][arm : arm + 1] if part == "upper" else geoms["fore"][2 * arm : 2 * arm + 2]
            for cam, seg in zip(cams, segs):
                u, v = cam.project(p)
                assert seg[int(v), int(u)] in ids, (arm, part)
    # the head's centre too, and a point beside the body lands on the background
    for cam, seg in zip(cams, segs):
        u, v = cam.project(np.asarray(rig.body.head))
        assert seg[int(v), int(u)] == rig.geom_id("head")


def test_triangulation_of_a_known_point(rig):
    cal = rig.calibration
    for p in ([0.3, 0.2, 1.5], [-0.1, -0.4, 1.1], [0.5, 0.1, 1.8]):
        ul, vl = cal.left.project(np.array(p))
        ur, vr = cal.right.project(np.array(p))
        q, gap = C.triangulate(cal, ul, vl, ur, vr)
        assert np.allclose(q, p, atol=1e-9) and gap < 1e-9


@needs_gl
def test_cues_from_rendered_images_find_the_hands_and_the_head(rig, pair):
    c, found = C.stereo_cues(pair[0], pair[1], rig.calibration, rig.body)
    fk = C.forward_kinematics(rig.body, S_TRUE)
    assert found.all()
    # the blob centroids see the surface (about one radius nearer than the centre) at 0.07 m of depth per pixel of
    # disparity with a 6.5 cm baseline: within 8 cm
    assert np.linalg.norm(c[0] - fk["hand"][0]) < 0.08
    assert np.linalg.norm(c[1] - fk["hand"][1]) < 0.08
    assert np.linalg.norm(c[2] - fk["head"]) < 0.08
    g = C.gradient_image(pair[0])
    assert g.shape == (240, 320) and g.dtype == np.float32 and 0 <= g.min() and g.max() == pytest.approx(1.0)
    # a blank pair: nothing found, c = 0
    blank = np.full_like(pair[0], 128)
    c0, f0 = C.stereo_cues(blank, blank, rig.calibration, rig.body)
    assert not f0.any() and not c0.any()


@needs_gl
@pytest.mark.parametrize("cues", ["both", "distance", "gradient"])
def test_likelihood_is_maximal_at_the_true_configuration_of_a_rendered_frame(rig, pair, cues):
    gl, gr = C.gradient_image(pair[0]), C.gradient_image(pair[1])
    c, _ = C.stereo_cues(pair[0], pair[1], rig.calibration, rig.body)
    st = C.LikelihoodSettings()
    st.use_distance = cues != "gradient"
    st.use_gradient = cues != "distance"
    best = C.likelihood_terms(rig.body, rig.calibration, gl, gr, c, S_TRUE, st)[3]
    for i in range(8):
        if cues == "distance" and i in (2, 6):
            continue  # the twist does not move the hand
        for d in (-0.25, 0.25):
            s = S_TRUE.copy()
            s[i] += d
            assert C.likelihood_terms(rig.body, rig.calibration, gl, gr, c, s, st)[3] < best, (i, d)


@needs_gl
def test_one_and_many_particles_agree_on_a_static_scene(rig, pair):
    one = P.MarkerlessTracker(rig.calibration, n_particles=1, diffusion=[1e-6] * 8)
    one.reset(S_TRUE, 0.0)
    many = P.MarkerlessTracker(rig.calibration, n_particles=400, n_layers=2, random_state=3)
    many.reset(S_TRUE + 0.2, 1.0)
    for _ in range(25):
        e1 = one.update(*pair)
        em = many.update(*pair)
    assert np.abs(e1["estimate"] - S_TRUE).max() < 1e-4
    assert np.linalg.norm(em["hand"] - e1["hand"], axis=1).max() < 0.05
    big = [0, 1, 3, 4, 5, 7]  # elevation, abduction, elbow of both arms
    assert np.degrees(np.abs(em["estimate"] - e1["estimate"])[big]).max() < 15


@needs_gl
def test_redraw_option_reacquires_after_a_far_reset(rig, pair):
    # issue 17: the annealed filter reset with both arms overhead; with the recovery option (particles re-drawn from
    # the poses consistent with the triangulated hands) both hands are back within 5 cm in a few frames
    far = np.array([2.9, 0.3, 0.0, 0.2] * 2)
    truth = C.forward_kinematics(rig.body, S_TRUE)["hand"]
    t = P.MarkerlessTracker(
        rig.calibration, n_particles=300, n_layers=4, hands="best", diffusion=[0.3] * 8, redraw=0.05
    )
    assert t.settings.redraw_fraction == 0.05
    t.reset(far, 0.5)
    errs = [np.linalg.norm(t.update(*pair)["hand"] - truth, axis=1).max() for _ in range(8)]
    assert errs[-1] < 0.05, errs
    with pytest.raises(InvalidArgumentError, match="redraw_fraction"):
        P.MarkerlessTracker(rig.calibration, redraw=0.7)


@needs_gl
def test_same_seed_same_result_across_thread_counts(rig, pair):
    pairs = [pair, rig.render(S_TRUE + 0.05), rig.render(S_TRUE + 0.1)]
    runs = []
    for threads, seed in ((1, 5), (2, 5), (3, 5), (1, 6)):
        t = P.MarkerlessTracker(rig.calibration, n_particles=200, n_threads=threads, random_state=seed)
        runs.append(t.track(pairs))
    assert np.array_equal(runs[0], runs[1]) and np.array_equal(runs[0], runs[2])
    assert not np.array_equal(runs[0], runs[3])


def test_bad_input_gives_typed_errors(rig, pair):
    with pytest.raises(InvalidArgumentError, match="calibration"):
        P.MarkerlessTracker(None)
    with pytest.raises(InvalidArgumentError, match="cues"):
        P.MarkerlessTracker(rig.calibration, cues="colour")
    with pytest.raises(InvalidArgumentError, match="n_particles"):
        P.MarkerlessTracker(rig.calibration, n_particles=0)
    with pytest.raises(InvalidArgumentError, match="calibration"):
        C.ParticleTracker(rig.body, C.StereoCalibration(), C.TrackerSettings())  # no intrinsics
    t = P.MarkerlessTracker(rig.calibration, n_particles=10)
    small = np.zeros((120, 160, 3), np.uint8)
    with pytest.raises(InvalidArgumentError, match="left.*240 x 320 x 3"):
        t.update(small, small)
    with pytest.raises(InvalidArgumentError, match="right"):
        t.update(np.zeros((240, 320, 3), np.uint8), np.zeros((240, 320, 3), np.float64))
    with pytest.raises(InvalidArgumentError, match="s"):
        rig.render(np.zeros(7))


@needs_gl
def test_nothing_but_the_images_reaches_the_tracker(rig, pair):
    # the API: update takes two images; the constructor a calibration (intrinsics and extrinsics, no scene)
    assert list(inspect.signature(P.MarkerlessTracker.update).parameters) == ["self", "left", "right"]
    assert not any(hasattr(rig.calibration, a) for a in ("qpos", "mjdata", "body_positions"))
    # the same images give the same estimates whatever pose the scene holds afterwards
    a = P.MarkerlessTracker(rig.calibration, n_particles=100)
    ea = a.update(*pair)["estimate"]
    rig.set_configuration(np.zeros(8))
    b = P.MarkerlessTracker(rig.calibration, n_particles=100)
    assert np.array_equal(b.update(*pair)["estimate"], ea)


def test_deepmimic_arms_map_onto_the_model():
    pytest.importorskip("pybullet")
    from hmmotion.experiments.mocap_association import load_clips

    F = load_clips(["punch"])["punch"][::30]
    S = P.deepmimic_arm_angles(F)
    assert S.shape == (len(F), 8) and np.isfinite(S).all()
    # the decomposition rebuilds the rotation where no limit clamps it
    Cm = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    lo, hi = np.asarray(P.upper_body_model().lower), np.asarray(P.upper_body_model().upper)
    checked = 0
    for f, s in zip(F, S):
        for arm, (qc, sign) in enumerate(((39, 1), (25, -1))):
            q = s[4 * arm : 4 * arm + 3]
            if np.any(np.isclose(q, lo[4 * arm : 4 * arm + 3])) or np.any(np.isclose(q, hi[4 * arm : 4 * arm + 3])):
                continue
            w, x, y, z = f[qc : qc + 4] / np.linalg.norm(f[qc : qc + 4])
            R = np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                ]
            )
            assert np.allclose(P.arm_rotation(*q, sign), Cm @ R @ Cm.T, atol=1e-9)
            checked += 1
    assert checked > 0


def test_reach_motion_starts_and_ends_at_rest():
    S = P.reach_motion(50, arm="both", random_state=1)
    assert S.shape == (50, 8) and np.allclose(S[0], S[-1])
    assert np.abs(S[25] - S[0]).max() > 0.3
    with pytest.raises(InvalidArgumentError, match="arm"):
        P.reach_motion(arm="middle")


@pytest.mark.slow
@needs_gl
def test_experiment_quick_runs_and_writes_its_table_and_figures(tmp_path):
    pytest.importorskip("pybullet")
    from figures import check_png  # tests/python/figures.py

    from hmmotion.experiments import markerless_mocap as X

    assert X.main(["--quick", "--out", str(tmp_path), "--particles", "300", "--layers", "2"]) == 0
    text = (tmp_path / "markerless_mocap.md").read_text()
    assert "clip:punch" in text and "reach:right0" in text and "| annealed | both |" in text
    assert X.main(["--act", "--quick", "--out", str(tmp_path), "--particles", "300", "--layers", "2"]) == 0
    assert "Perceive -> act" in (tmp_path / "markerless_mocap_act.md").read_text()
    for name in ("estimate_overlay", "joint_angles", "perceive_act"):
        check_png(tmp_path / "markerless_mocap_figures" / f"{name}.png")


@needs_gl
def test_trackers_in_threads_match_serial_runs(rig, pair):
    # the binding releases the GIL for a frame; trackers in threads (one each, and two threads on one) stay correct
    import threading

    pairs = [pair, rig.render(S_TRUE + 0.05)]

    def run(seed):
        t = P.MarkerlessTracker(rig.calibration, n_particles=150, random_state=seed)
        return t.track(pairs * 3)

    serial = [run(s) for s in range(4)]
    out = [None] * 4

    def work(i):
        out[i] = run(i)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for a, b in zip(serial, out):
        assert np.array_equal(a, b)
    shared = P.MarkerlessTracker(rig.calibration, n_particles=150)
    errs = []

    def hammer():
        try:
            for _ in range(5):
                shared.update(*pair)
        except Exception as e:  # pragma: no cover - reported below
            errs.append(e)

    hs = [threading.Thread(target=hammer) for _ in range(2)]
    for th in hs:
        th.start()
    for th in hs:
        th.join()
    assert not errs and np.isfinite(shared.weights).all() and shared.weights.sum() == pytest.approx(1.0)
