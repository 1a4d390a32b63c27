"""hmmotion.viz: the 3-D viewer (issue 20). The geometry and poses are checked against MuJoCo and the robot layer;
the browser view by headless Chromium screenshots (Debian's chromium, WebGL on SwiftShader) whose pixels must show
the robot where it stands, move when the shown frame changes, and draw the tool's path."""

import os
import subprocess
import sys

import numpy as np
import pytest

from hmmotion._core import InvalidArgumentError

viser = pytest.importorskip("viser", reason="the viewer needs viser (the viz extra)")
from figures import check_png  # noqa: E402 - tests/python/figures.py

from hmmotion import viz  # noqa: E402

CHROMIUM = viz.find_chromium()
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH (Debian: apt-get install chromium; .ci/run installs it)"
)


@pytest.fixture(scope="module")
def panda():
    from hmmotion.sim import Board, SceneOptions

    board = Board(position=(0.62, 0.0, 0.45), normal=(-1.0, 0.0, 0.0), size=(0.5, 0.5))
    robot, scene = viz.robot_trajectory_scene("panda", SceneOptions(board=board))
    return robot, scene


def _trajectory(robot, n=40):
    q0 = 0.5 * (robot.lower_position_limit + robot.upper_position_limit)
    q0[3], q0[5] = -2.0, 1.9
    q = np.tile(q0, (n, 1))
    q[:, 1] = np.linspace(-0.7, 0.7, n)  # the shoulder swings the arm from leaning back to reaching forward
    return q


def test_geometry_is_the_robots_meshes_posed_by_forward_kinematics(panda):
    robot, scene = panda
    geoms = viz.scene_geometry(scene)
    names = [g.name for g in geoms]
    assert "board" in names and "floor" not in names  # planes are drawn as a grid
    links = [g for g in geoms if g.body != 0]
    assert len(links) >= 8 and all(g.vertices.shape[1] == 3 and len(g.faces) > 10 for g in links)
    assert all(g.color == viz.ROBOT_COLOR for g in links if g.name != "tool_tip")
    q = _trajectory(robot, 5)
    poses = viz.geom_poses(scene, q, geoms)
    assert poses.shape == (5, len(geoms), 7)
    np.testing.assert_allclose(np.linalg.norm(poses[..., 3:], axis=-1), 1.0, atol=1e-12)
    # the tool-tip sphere sits on the robot layer's end-effector frame
    tip = names.index("tool_tip")
    for k in range(5):
        p, _ = robot.frame_pose(q[k], "panda_hand_tcp")
        np.testing.assert_allclose(poses[k, tip, :3], p, atol=1e-9)
    board = names.index("board")
    assert np.ptp(poses[:, board, :3], axis=0).max() == 0.0  # static objects do not move


def test_any_urdf_file(tmp_path):
    from hmmotion import robots

    urdf = robots.urdf_path("xarm7")  # as a file, not by name: its movable joints, no tool frame
    robot, scene = viz.robot_trajectory_scene(urdf)
    assert scene.nq == robot.nq == 7
    links = [g for g in viz.scene_geometry(scene) if g.body != 0]
    assert len(links) >= 7
    q = np.zeros((3, 7))
    q[:, 0] = [0.0, 0.5, 1.0]
    with viz.view_trajectory(urdf, q, frame="link_eef", port=8196) as v:
        assert v.n_frames == 3
    with pytest.raises(InvalidArgumentError, match="q:"):
        viz.view_trajectory(urdf, np.zeros((3, 6)), port=8196)


def test_bad_input_names_the_argument(panda):
    robot, scene = panda
    with pytest.raises(InvalidArgumentError, match="q:"):
        viz.geom_poses(scene, np.zeros((3, 5)), viz.scene_geometry(scene))
    with pytest.raises(InvalidArgumentError, match="t:"):
        viz.MotionViewer(scene, _trajectory(robot, 4), t=[0, 1, 1, 2], port=8190)
    with pytest.raises(InvalidArgumentError, match="path:"):
        viz.MotionViewer(scene, _trajectory(robot, 4), path=np.zeros((4, 2)), port=8190)
    with pytest.raises(InvalidArgumentError, match=r"demonstrations\[1\]:"):
        viz.MotionViewer(scene, _trajectory(robot, 4), demonstrations=[np.zeros((3, 3)), np.ones((1, 3))], port=8190)
    import socket

    with socket.socket() as sock:  # no server was left behind by the refused viewers
        sock.bind(("127.0.0.1", 8190))
    with pytest.raises(InvalidArgumentError, match="robot:"):
        viz.robot_trajectory_scene("no-such-robot")


def test_playback_follows_time_and_the_slider(panda):
    robot, scene = panda
    q = _trajectory(robot, 91)  # 3 s at 30 Hz
    with viz.MotionViewer(scene, q, t=np.linspace(0, 3.0, 91), fps=10, port=8191) as v:
        assert v.n_frames == 31 and v.times[-1] == pytest.approx(3.0)
        v.show_frame(30)
        assert v.frame == 30 and v._slider.value == pytest.approx(3.0)
        v._slider.value = 1.0  # what a user's drag does
        assert v.frame == 10
        v._speed.value = "2x"
        v.play()
        import time

        time.sleep(0.6)
        v.pause()
        assert v.frame > 10 and not v.playing
        with pytest.raises(InvalidArgumentError, match="i:"):
            v.show_frame(31)


def _orange(img):
    """The robot's pixels: ROBOT_COLOR (235, 125, 35) under any shading (red well above green above blue)."""
    a = img.astype(int)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    return (r > 90) & (r - g > 40) & (g - b > 25)


def _blue(img):
    a = img.astype(int)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    return (b > 120) & (b - r > 80) & (b - g > 50)


@needs_chromium
def test_chromium_screenshot_shows_the_robot_and_follows_the_frame(panda, tmp_path):
    from PIL import Image

    robot, scene = panda
    q = _trajectory(robot)
    path = np.array([robot.frame_pose(x, "panda_hand_tcp")[0] for x in q])
    # a page Chromium shot before every mesh had arrived (its virtual time is not tied to the websocket) is shot
    # again in a new viewer session, up to 3 sessions; the robot must then be there in both frames
    for _session in range(3):
        with viz.MotionViewer(scene, q, path=path, port=8192, frame=0) as v:
            first = v.screenshot(tmp_path / "first.png", size=(800, 600))
            v.show_frame(v.n_frames - 1)
            last = v.screenshot(tmp_path / "last.png", size=(800, 600))
        a = np.asarray(Image.open(first).convert("RGB"))
        b = np.asarray(Image.open(last).convert("RGB"))
        # the 3-D canvas: left of the panel (about 270 px on the right), below the software-WebGL notice (top left)
        ma, mb = _orange(a)[190:, :520], _orange(b)[190:, :520]
        if ma.mean() > 0.01 and mb.mean() > 0.01:
            break
    check_png(first)
    assert ma.mean() > 0.01 and mb.mean() > 0.01, (ma.mean(), mb.mean())
    ys, xs = np.nonzero(ma)
    assert 0.1 * 520 < xs.mean() < 0.9 * 520, xs.mean()  # the robot stands inside the canvas
    # the arm swung forward: the two masks differ, and the robot's centre moved towards the board (right)
    iou = (ma & mb).sum() / (ma | mb).sum()
    assert iou < 0.7, iou
    assert np.nonzero(mb)[1].mean() - xs.mean() > 15
    assert _blue(a[:, :520]).sum() > 50  # the tool's path


@needs_chromium
def test_hmmotion_view_writes_a_screenshot(tmp_path):
    from PIL import Image

    from hmmotion import robots

    r = robots.load("panda")
    q = _trajectory(r, 20)
    np.savetxt(tmp_path / "q.csv", q, delimiter=",")
    out = tmp_path / "view.png"
    cmd = [sys.executable, "-m", "hmmotion", "view", "panda", "--q", str(tmp_path / "q.csv"), "--dt", "0.1"]
    cmd += ["--screenshot", str(out), "--size", "640x480", "--time", "1.0", "--port", "8193"]
    for _session in range(3):  # a page shot before every mesh arrived is shot again (see the test above)
        res = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, CI="true"), timeout=600)
        assert res.returncode == 0, res.stderr[-2000:]
        assert "wrote" in res.stdout and "t = 1.00 s of 1.90 s" in res.stdout, res.stdout
        img = np.asarray(Image.open(out).convert("RGB"))
        if _orange(img)[190:, :370].mean() > 0.01:
            break
    check_png(out)
    assert img.shape == (480, 640, 3) and _orange(img)[190:, :370].mean() > 0.01


def test_hmmotion_view_errors_are_one_line(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "hmmotion", "view", "panda"], capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 2 and res.stderr.startswith("hmmotion view: error: --q:"), res.stderr


def test_robot_coverage_counts_the_robots_colour_under_shading(tmp_path):
    from PIL import Image

    img = np.full((40, 50, 3), 255, np.uint8)  # white page
    img[:, :10] = (235, 125, 35)  # the robot, lit
    img[:, 10:20] = (118, 63, 18)  # the robot in shade (half the value, same hue)
    img[:, 20:25] = (40, 40, 40)  # dark grid lines
    img[:, 25:30] = (70, 130, 230)  # the blue path
    Image.fromarray(img).save(tmp_path / "shot.png")
    assert viz.robot_coverage(tmp_path / "shot.png") == pytest.approx(20 / 50)
    assert viz.robot_coverage(tmp_path / "shot.png", color=(70, 130, 230)) == pytest.approx(5 / 50)
    with pytest.raises(InvalidArgumentError, match="attempts:"):
        viz.MotionViewer.screenshot(None, tmp_path / "x.png", attempts=0)  # checked before anything else
