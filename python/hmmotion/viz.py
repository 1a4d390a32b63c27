"""Interactive 3-D view in the browser of a robot executing a motion (viser): the robot's meshes moving through a
recorded or planned joint trajectory, the path of its tool as a polyline, demonstrations as further polylines, and
the scene's objects (table, board), with playback controls (play/pause, a time slider, the speed).

The geometry is the MuJoCo model's (:mod:`hmmotion.sim`): the same URDF collision meshes (example-robot-data's
STL files) and scene boxes that the simulation and its offscreen renderer use, posed by MuJoCo's forward kinematics
at every frame, so what the viewer shows is what was simulated. ``hmmotion view`` is the command-line front end;
:func:`screenshot` renders a view with headless Chromium (Debian's ``chromium``; WebGL through SwiftShader).

Needs the ``viz`` extra (``pip install "hmmotion[viz]"``: viser); nothing is downloaded at run time (the viewer's
web client ships in the viser wheel).

Examples
--------
>>> from hmmotion import viz
>>> from hmmotion.sim import robot_scene
>>> robot, scene = robot_scene("panda")                          # doctest: +SKIP
>>> v = viz.MotionViewer(scene, q_trajectory, t=times, path=tip)  # doctest: +SKIP
>>> print(v.url)                                                 # doctest: +SKIP
http://127.0.0.1:8080
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from hmmotion._core import InvalidArgumentError

__all__ = [
    "Geom",
    "MotionViewer",
    "ROBOT_COLOR",
    "PATH_COLOR",
    "DEMO_COLORS",
    "scene_geometry",
    "geom_poses",
    "find_chromium",
    "screenshot",
    "robot_coverage",
    "available",
    "robot_trajectory_scene",
    "view_trajectory",
    "view_recording",
]

#: the robot's colour in the viewer (RGB 0-255); the URDF collision meshes carry no colour of their own
ROBOT_COLOR = (235, 125, 35)
#: the executed path's colour
PATH_COLOR = (30, 90, 220)
#: the demonstrations' colours, in turn
DEMO_COLORS = ((40, 160, 70), (150, 60, 170), (120, 120, 120), (200, 40, 120))
_ROBOT_RGBA = (0.92, 0.92, 0.95, 1.0)  # what hmmotion.sim gives the robot's meshes


def available() -> Tuple[bool, str]:
    """Whether the viewer can run here.

    Returns
    -------
    ok : bool
    why : str
        Empty when ``ok``; otherwise what is missing and how to install it.
    """
    try:
        import viser  # noqa: F401
    except ImportError as e:
        return False, f"the viewer needs viser (pip install 'hmmotion[viz]'): {e}"
    return True, ""


@dataclass
class Geom:
    """One MuJoCo geom as a triangle mesh in its own frame.

    Parameters
    ----------
    name : str
        The geom's name, or ``geom<i>`` when it has none.
    index : int
        Its MuJoCo geom id.
    body : int
        The MuJoCo body id carrying it (0: the world, a static object).
    vertices : ndarray, shape (V, 3)
        m, in the geom's frame.
    faces : ndarray of int, shape (F, 3)
    color : (int, int, int)
        RGB, 0-255.
    opacity : float
        1 opaque.
    """

    name: str
    index: int
    body: int
    vertices: np.ndarray
    faces: np.ndarray
    color: Tuple[int, int, int]
    opacity: float = 1.0


def _primitive(kind: str, size: np.ndarray):
    """(vertices, faces) of a MuJoCo primitive of ``size`` (MuJoCo's half-sizes) through trimesh."""
    import trimesh

    if kind == "box":
        m = trimesh.creation.box(extents=2.0 * size[:3])
    elif kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    elif kind == "capsule":
        m = trimesh.creation.capsule(height=2.0 * size[1], radius=size[0], count=[16, 16])
    elif kind == "cylinder":
        m = trimesh.creation.cylinder(radius=size[0], height=2.0 * size[1], sections=24)
    elif kind == "ellipsoid":
        m = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        m.apply_scale(size[:3])
    else:
        return None
    return np.asarray(m.vertices, dtype=np.float32), np.asarray(m.faces, dtype=np.uint32)


def scene_geometry(scene, robot_color: Sequence[int] = ROBOT_COLOR) -> List[Geom]:
    """The visible geoms of a MuJoCo scene as triangle meshes.

    Mesh geoms keep MuJoCo's vertices (the URDF's collision meshes, re-centred by MuJoCo, which the geom's pose
    accounts for); boxes, spheres, capsules, cylinders and ellipsoids are triangulated. Planes (the floor) are left
    out (the viewer draws a grid), as are fully transparent geoms (sensor sites) and groups MuJoCo hides by
    default (3-5).

    Parameters
    ----------
    scene : hmmotion.sim.MujocoScene
    robot_color : (int, int, int), default ROBOT_COLOR
        RGB 0-255 of the robot's meshes (those :mod:`hmmotion.sim` gives its default near-white).

    Returns
    -------
    list of Geom
    """
    import mujoco

    m = scene.model
    kinds = {
        int(mujoco.mjtGeom.mjGEOM_BOX): "box",
        int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
        int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
        int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
        int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    }
    out = []
    for i in range(m.ngeom):
        rgba = np.asarray(m.geom_rgba[i], dtype=float)
        if rgba[3] <= 0.0 or m.geom_group[i] >= 3:
            continue
        gtype = int(m.geom_type[i])
        if gtype == int(mujoco.mjtGeom.mjGEOM_MESH):
            k = int(m.geom_dataid[i])
            v0, nv = int(m.mesh_vertadr[k]), int(m.mesh_vertnum[k])
            f0, nf = int(m.mesh_faceadr[k]), int(m.mesh_facenum[k])
            mesh = (
                np.asarray(m.mesh_vert[v0 : v0 + nv], dtype=np.float32),
                np.asarray(m.mesh_face[f0 : f0 + nf], dtype=np.uint32),
            )
        else:
            mesh = _primitive(kinds.get(gtype, ""), np.asarray(m.geom_size[i], dtype=float))
        if mesh is None:
            continue
        if np.allclose(rgba, _ROBOT_RGBA):
            color = tuple(int(c) for c in robot_color)
        else:
            # near-white objects (the whiteboard) get a light grey, or they vanish on the white background
            color = tuple(int(round(255 * min(c, 0.85))) for c in rgba[:3])
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or f"geom{i}"
        out.append(Geom(name, i, int(m.geom_bodyid[i]), mesh[0], mesh[1], color, float(rgba[3])))  # type: ignore
    return out


def geom_poses(scene, q: np.ndarray, geoms: Sequence[Geom]) -> np.ndarray:
    """Every geom's world pose along a joint trajectory (MuJoCo forward kinematics).

    Parameters
    ----------
    scene : hmmotion.sim.MujocoScene
        Its state is overwritten.
    q : ndarray, shape (T, scene.nq)
        Positions in the robot layer's convention.
    geoms : sequence of Geom

    Returns
    -------
    ndarray, shape (T, len(geoms), 7)
        [x, y, z (m), w, x, y, z (unit quaternion)] per frame and geom.

    Raises
    ------
    InvalidArgumentError
        Naming ``q`` if its shape is not (T, nq) or a value is not finite.
    """
    import mujoco

    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != scene.nq or q.shape[0] < 1 or not np.all(np.isfinite(q)):
        raise InvalidArgumentError(f"q: expected finite joint positions of shape (T, {scene.nq}), got {q.shape}")
    idx = [g.index for g in geoms]
    out = np.empty((q.shape[0], len(idx), 7))
    quat = np.empty(4)
    for t, qt in enumerate(q):
        scene.set_state(q=qt)
        for j, i in enumerate(idx):
            out[t, j, :3] = scene.data.geom_xpos[i]
            mujoco.mju_mat2Quat(quat, scene.data.geom_xmat[i])
            out[t, j, 3:] = quat
    return out


def _as_path(p, what: str) -> np.ndarray:
    a = np.asarray(p, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < 2 or not np.all(np.isfinite(a)):
        raise InvalidArgumentError(f"{what}: expected a finite (N >= 2, 3) polyline in m, got shape {a.shape}")
    return a


def _segments(path: np.ndarray) -> np.ndarray:
    return np.stack([path[:-1], path[1:]], axis=1).astype(np.float32)


class MotionViewer:
    """A robot executing a joint trajectory, in the browser (a viser server on ``host:port``).

    The scene holds the robot's and the objects' meshes (:func:`scene_geometry`), the tool's path (``path``) and
    each demonstration as a polyline, and a grid on the floor. The panel has a play/pause checkbox, a time slider
    (s), a speed selector and a loop switch; every connected browser sees the same frame.

    Parameters
    ----------
    scene : hmmotion.sim.MujocoScene
        The robot and its objects (its state is overwritten while the poses are computed).
    q : array_like, shape (T, scene.nq)
        The joint trajectory (robot layer's convention).
    t : array_like, shape (T,), optional
        Its times, s, increasing; default 0, 1/fps, 2/fps, ...
    path : array_like, shape (N, 3), optional
        The executed tool path, m, world (e.g. ``Recording.tool_position``).
    demonstrations : sequence of array_like, shape (N_i, 3)
        The demonstrated tool paths, m, world.
    fps : float, default 30
        The playback rate: a trajectory sampled faster is shown every ``1/fps`` s.
    robot_color : (int, int, int), default ROBOT_COLOR
    title : str, default "hmmotion"
        Shown at the top of the panel.
    host : str, default "127.0.0.1"
        Where to listen ("0.0.0.0" for other machines).
    port : int, default 8080
        The first port to try (viser moves to the next free one; :attr:`url` tells).
    camera : (position, look_at), optional
        The initial camera, m, world; default looking at the robot's base from the front right, above.
    play : bool, default False
        Start playing.
    frame : int, default 0
        The frame shown first.

    Attributes
    ----------
    server : viser.ViserServer
    times : ndarray, shape (T',)
        The times of the frames shown, s.
    url : str

    Raises
    ------
    InvalidArgumentError
        Naming ``q``, ``t``, ``path``, ``demonstrations``, ``fps`` or ``frame``.
    ImportError
        Without viser (the ``viz`` extra).
    """

    def __init__(
        self,
        scene,
        q,
        t=None,
        *,
        path=None,
        demonstrations: Sequence[Any] = (),
        fps: float = 30.0,
        robot_color: Sequence[int] = ROBOT_COLOR,
        title: str = "hmmotion",
        host: str = "127.0.0.1",
        port: int = 8080,
        camera: Optional[Tuple[Sequence[float], Sequence[float]]] = None,
        play: bool = False,
        frame: int = 0,
    ):
        import viser

        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            q = q[None, :]
        if not fps > 0:
            raise InvalidArgumentError(f"fps: expected a positive rate, got {fps!r}")
        if t is None:
            t = np.arange(q.shape[0]) / fps
        t = np.asarray(t, dtype=float).reshape(-1)
        if t.shape[0] != q.shape[0] or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InvalidArgumentError(f"t: expected {q.shape[0]} increasing finite times, got shape {t.shape}")
        # one frame per 1/fps s of the trajectory (the nearest sample at or before each frame time)
        shown = np.arange(t[0], t[-1] + 0.5 / fps, 1.0 / fps)
        keep = np.clip(np.searchsorted(t, shown + 1e-12, side="right") - 1, 0, len(t) - 1)
        keep = np.unique(keep)
        self.times = t[keep] - t[0]
        if not 0 <= int(frame) < len(keep):
            raise InvalidArgumentError(f"frame: expected 0 <= frame < {len(keep)}, got {frame!r}")
        self._robot_color = tuple(int(c) for c in robot_color)
        self.geoms = scene_geometry(scene, robot_color)
        self._poses = geom_poses(scene, q[keep], self.geoms)
        moving = [j for j, g in enumerate(self.geoms) if g.body != 0]
        self._moving = moving
        # every argument checked before the server starts (a refused viewer leaves no server behind)
        pa = None if path is None else _as_path(path, "path")
        demos = [_as_path(d, f"demonstrations[{k}]") for k, d in enumerate(demonstrations)]

        with contextlib.redirect_stdout(io.StringIO()):  # its banner (hmmotion says where it listens: url)
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        s = self.server
        s.scene.set_up_direction("+z")
        s.gui.configure_theme(control_width="small", show_logo=False, show_share_button=False)
        s.gui.main_panel.dock_right()  # a column on the right: the canvas is never covered
        # the default environment map washes the colours out; the default lights keep the shading
        s.scene.configure_environment_map(hdri="warehouse", environment_intensity=0.35)
        s.scene.add_grid("/floor", width=3.0, height=3.0, cell_size=0.1, section_size=0.5, plane="xy")
        self._handles = []
        for j, g in enumerate(self.geoms):
            p = self._poses[frame, j]
            h = s.scene.add_mesh_simple(
                f"/{'robot' if g.body else 'scene'}/{g.name}",
                g.vertices,
                g.faces,
                color=g.color,
                opacity=None if g.opacity >= 1.0 else g.opacity,
                position=p[:3],
                wxyz=p[3:],
            )
            self._handles.append(h)
        if pa is not None:
            s.scene.add_line_segments("/path", _segments(pa), PATH_COLOR, thickness=4.0, thickness_units="screen")
        for k, da in enumerate(demos):
            color = DEMO_COLORS[k % len(DEMO_COLORS)]
            s.scene.add_line_segments(
                f"/demonstrations/{k}", _segments(da), color, thickness=2.0, thickness_units="screen"
            )
        if camera is None:
            camera = ((0.45, -1.9, 1.0), (0.35, 0.0, 0.4))
        s.initial_camera.position = np.asarray(camera[0], dtype=float).reshape(3)
        s.initial_camera.look_at = np.asarray(camera[1], dtype=float).reshape(3)

        s.gui.add_markdown(f"**{title}**")
        # the GUI handles' values are set here too (viser's stubs call them read-only; they are not)
        self._play: Any = s.gui.add_checkbox("Play", bool(play), hint="play or pause the motion")
        T = float(self.times[-1]) if len(self.times) > 1 else 1.0
        self._slider: Any = s.gui.add_slider(
            "Time (s)",
            0.0,
            T,
            float(np.round(T / max(len(self.times) - 1, 1), 4)) or 0.001,
            float(self.times[frame]),
            hint="the time shown",
        )
        self._speed: Any = s.gui.add_dropdown("Speed", ("0.25x", "0.5x", "1x", "2x"), initial_value="1x")
        self._loop: Any = s.gui.add_checkbox("Loop", True, hint="start again at the end")
        self._frame = int(frame)
        self._clock = float(self.times[self._frame])
        self._lock = threading.RLock()  # setting the slider runs its callback in the same thread
        self._syncing = False
        self._slider.on_update(self._on_slider)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="hmmotion-viz", daemon=True)
        self._thread.start()

    # ---- state ----------------------------------------------------------------------------------------------
    @property
    def url(self) -> str:
        """str: Where a browser shows the view."""
        host = self.server.get_host()
        host = "127.0.0.1" if host in ("0.0.0.0", "") else host
        return f"http://{host}:{self.server.get_port()}"

    @property
    def n_frames(self) -> int:
        """int: Frames of the playback."""
        return len(self.times)

    @property
    def frame(self) -> int:
        """int: The frame shown."""
        return self._frame

    @property
    def playing(self) -> bool:
        """bool: Whether the motion is playing."""
        return bool(self._play.value)

    def _nearest(self, time_s: float) -> int:
        return int(np.clip(np.searchsorted(self.times, time_s - 1e-9), 0, len(self.times) - 1))

    def _on_slider(self, _event) -> None:
        if not self._syncing:  # a user moved it (not _show)
            self._show(self._nearest(float(self._slider.value)), from_slider=True)

    def _show(self, i: int, from_slider: bool = False) -> None:
        with self._lock:
            self._frame = int(i)
            self._clock = float(self.times[i])
            with self.server.atomic():
                for j in self._moving:
                    p = self._poses[i, j]
                    self._handles[j].position = p[:3]
                    self._handles[j].wxyz = p[3:]
            if not from_slider:
                self._syncing = True
                try:
                    self._slider.value = float(self.times[i])
                finally:
                    self._syncing = False

    def show_frame(self, i: int) -> None:
        """Show frame ``i`` (pauses nothing).

        Parameters
        ----------
        i : int
            0 <= i < n_frames.

        Raises
        ------
        InvalidArgumentError
            Naming ``i``.
        """
        if not 0 <= int(i) < self.n_frames:
            raise InvalidArgumentError(f"i: expected 0 <= i < {self.n_frames}, got {i!r}")
        self._show(int(i))

    def play(self) -> None:
        """Start (or go on) playing."""
        self._play.value = True

    def pause(self) -> None:
        """Pause on the frame shown."""
        self._play.value = False

    def _run(self) -> None:
        """The playback clock: advances the shown time by the elapsed wall time x the speed while playing."""
        last = time.monotonic()
        while not self._stop.wait(1.0 / 60.0):
            now = time.monotonic()
            dt, last = now - last, now
            if not self._play.value or self.n_frames < 2:
                continue
            clock = self._clock + dt * float(str(self._speed.value).rstrip("x"))
            if clock > self.times[-1]:
                if not self._loop.value:
                    self._play.value = False
                    continue
                clock = 0.0
            i = int(np.clip(np.searchsorted(self.times, clock, side="right") - 1, 0, self.n_frames - 1))
            if i != self._frame:
                self._show(i)
            self._clock = clock

    def serve(self, seconds: Optional[float] = None) -> None:
        """Block while the view is served: ``seconds``, or until Ctrl-C (then the server is closed).

        Parameters
        ----------
        seconds : float, optional
        """
        try:
            if seconds is None:
                while True:
                    time.sleep(1.0)
            else:
                time.sleep(float(seconds))
        except KeyboardInterrupt:
            pass
        finally:
            self.close()

    def close(self) -> None:
        """Stop the playback thread and the server."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    def __enter__(self) -> MotionViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def screenshot(
        self, out: Union[str, Path], size: Tuple[int, int] = (1024, 768), attempts: int = 4, **kwargs
    ) -> Path:
        """A PNG of this view through headless Chromium (:func:`screenshot`).

        Chromium's virtual time can run out before every mesh has reached the page (it runs ahead while the page
        waits on the server), so one shot may show the robot in part or not at all, even on an idle machine. The
        shot is therefore repeated until two consecutive shots show the robot's colour over the same share of the
        image (within 10%, and at least 0.5%), up to ``attempts`` shots; the shot with the most robot is kept
        when no two agree.

        Parameters
        ----------
        out : str or Path
        size : (int, int), default (1024, 768)
            Pixels.
        attempts : int, default 4
            Shots at most (>= 1).
        **kwargs
            Passed to :func:`screenshot`.

        Returns
        -------
        Path

        Raises
        ------
        InvalidArgumentError
            Naming ``attempts`` when it is below 1.
        """
        if int(attempts) < 1:
            raise InvalidArgumentError(f"attempts: expected at least 1, got {attempts!r}")
        out = Path(out)
        best: Optional[Path] = None
        best_cover, last = -1.0, None
        with tempfile.TemporaryDirectory(prefix="hmmotion-shots-") as tmp:
            for k in range(int(attempts)):
                shot = screenshot(self.url, Path(tmp) / f"shot{k}.png", size=size, **kwargs)
                cover = robot_coverage(shot, self._robot_color)
                if cover > best_cover:
                    best, best_cover = shot, cover
                if last is not None and cover >= 0.005 and abs(cover - last) <= 0.1 * max(cover, last):
                    break
                last = cover
            assert best is not None  # attempts >= 1
            shutil.copyfile(best, out)
        return out


# ---- convenience ------------------------------------------------------------------------------------------------
def robot_trajectory_scene(robot: str, options=None):
    """A robot (a name of :mod:`hmmotion.robots` or a URDF file) and its MuJoCo scene.

    Parameters
    ----------
    robot : str
        "panda", "xarm7", "g1", ... or a URDF path (its movable joints, fixed base).
    options : hmmotion.sim.SceneOptions, optional
        A board, a table, the tool frame.

    Returns
    -------
    robot : hmmotion.robots.Robot
    scene : hmmotion.sim.MujocoScene

    Raises
    ------
    InvalidArgumentError
        Naming ``robot`` when it is neither a known name nor a URDF file.
    """
    from hmmotion import robots
    from hmmotion.sim import build_scene, robot_scene

    if robot in robots.names():
        return robot_scene(robot, options)
    if not os.path.isfile(str(robot)):
        raise InvalidArgumentError(f"robot: expected one of {', '.join(robots.names())} or a URDF file, got {robot!r}")
    r = robots.Robot(str(robot))
    return r, build_scene(str(robot), r.joint_names, (), r.effort_limit, options)


def view_trajectory(robot, q, t=None, frame: Optional[str] = None, **kwargs) -> MotionViewer:
    """View a joint trajectory of a robot, with the path of one of its frames.

    Parameters
    ----------
    robot : str
        A name of :mod:`hmmotion.robots` or a URDF file.
    q : array_like, shape (T, nq)
        Joint positions (robot layer's convention).
    t : array_like, shape (T,), optional
        s; default 1/fps apart.
    frame : str, optional
        Whose path to draw; default the robot's end effector (a named robot) or none.
    **kwargs
        Passed to :class:`MotionViewer` (``demonstrations``, ``port``, ``play``, ...).

    Returns
    -------
    MotionViewer

    Raises
    ------
    InvalidArgumentError
        Naming ``robot``, ``frame`` or ``q``.
    """
    from hmmotion import robots

    r, scene = robot_trajectory_scene(robot)
    if frame is None and robot in robots.names():
        frame = robots.spec(robot).end_effector
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.shape[1] != scene.nq:
        raise InvalidArgumentError(f"q: expected {scene.nq} joint positions per row for {robot!r}, got {q.shape}")
    path = None
    if frame is not None and q.shape[0] >= 2:
        path = np.array([r.frame_pose(x, frame)[0] for x in q])
    kwargs.setdefault("title", f"{os.path.basename(str(robot))}: {q.shape[0]} frames")
    return MotionViewer(scene, q, t, path=path, **kwargs)


def view_recording(scene, rec, demonstrations: Sequence[Any] = (), **kwargs) -> MotionViewer:
    """View a simulated run (:func:`hmmotion.sim.run`) with its tool path and demonstrated paths.

    Parameters
    ----------
    scene : hmmotion.sim.MujocoScene
        The scene it ran in (or a copy built the same way).
    rec : hmmotion.sim.Recording
    demonstrations : sequence of Recording or array_like (N_i, 3)
        Demonstrations: recordings (their tool path is drawn) or paths, m, world.
    **kwargs
        Passed to :class:`MotionViewer`.

    Returns
    -------
    MotionViewer
    """
    paths = [d.tool_position if hasattr(d, "tool_position") else d for d in demonstrations]
    path = rec.tool_position if np.all(np.isfinite(rec.tool_position)) else None
    return MotionViewer(scene, rec.q, rec.t, path=path, demonstrations=paths, **kwargs)


# ---- hmmotion view -----------------------------------------------------------------------------------------------
def _size(text: str):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        w = h = 0
    if w < 16 or h < 16:
        raise InvalidArgumentError(f"--size: expected WIDTHxHEIGHT of at least 16x16 pixels, got {text!r}")
    return w, h


def _drawing_viewer(args, kwargs) -> MotionViewer:
    """The drawing experiment's learned controller run on its board (``hmmotion simulate``'s run)."""
    from hmmotion._cli_tools import run_drawing
    from hmmotion.experiments import smc_drawing as sd

    args.models = args.source
    rec, center, wall, q_home = run_drawing(args)
    print(f"{args.motion}, {args.kind}: {args.duration:g} s simulated in {wall:.1f} s")
    demos = []
    if args.demos > 0:
        _, recorded = sd.record_demos(args.motion, args.demos, np.random.default_rng(args.random_state), q_home)
        demos = [r for _, r in recorded]
    _, scene = sd.make_scene(center)
    kwargs.setdefault("title", f"{args.motion} ({args.kind}), board {100 * args.board_offset:+.1f} cm")
    kwargs.setdefault("camera", ((-0.35, -1.1, 0.95), (0.55, 0.0, 0.42)))  # over the robot's shoulder, onto the board
    return view_recording(scene, rec, demos, **kwargs)


def cmd_view(args) -> int:
    """``hmmotion view``: serve the view (until Ctrl-C or ``--seconds``), or write ``--screenshot`` and exit."""
    from hmmotion._cli_tools import CliError

    ok, why = available()
    if not ok:
        raise CliError(why)
    size = _size(args.size)
    if args.screenshot and find_chromium() is None:
        raise CliError("--screenshot: no Chromium found (apt-get install chromium, or set HMMOTION_CHROMIUM)")
    kwargs = dict(host=args.host, port=args.port, fps=args.fps, play=not args.screenshot)
    if os.path.isdir(args.source):
        v = _drawing_viewer(args, kwargs)
    else:
        if args.q is None:
            raise CliError("--q: a robot needs a joint trajectory file (CSV or .npy, one row per frame)")
        from hmmotion.cli import _read_sequences

        (_, q), *rest = _read_sequences([args.q] + list(args.demos_files or []))
        t = None if args.dt is None else np.arange(q.shape[0]) * args.dt
        demos = [x[:, :3] for _, x in rest]
        v = view_trajectory(args.source, q, t, frame=args.frame, demonstrations=demos, **kwargs)
    with v:
        if args.time is not None:
            v.show_frame(v._nearest(args.time))
        if args.screenshot:
            from hmmotion.cli import _check_out

            _check_out(args.screenshot, "--screenshot")
            v.screenshot(args.screenshot, size=size)
            print(f"wrote {args.screenshot} ({size[0]}x{size[1]}, t = {v.times[v.frame]:.2f} s of {v.times[-1]:.2f} s)")
            return 0
        print(f"viewer at {v.url} ({v.n_frames} frames, {v.times[-1]:.2f} s); Ctrl-C stops", flush=True)
        v.serve(args.seconds)
    return 0


def add_view_command(sub, formatter) -> None:
    """Add ``view`` to the subparsers ``sub``."""
    vi = sub.add_parser(
        "view",
        help="a robot executing a motion, in the browser (3-D, with playback controls)",
        formatter_class=formatter,
        description="SOURCE is a folder of the drawing experiment's trained files (its learned controller is run "
        "in MuJoCo and replayed, with the pen's path and --demos demonstrations), or a robot name or URDF with a "
        "joint trajectory --q. Serves the view at http://HOST:PORT until Ctrl-C (or --seconds), or writes "
        "--screenshot with headless Chromium.",
    )
    vi.add_argument("source", help="a folder of hmm_*.json / controller_*.json, or panda, xarm7, g1 or a URDF file")
    vi.add_argument("--q", default=None, help="joint trajectory (CSV or .npy, one row per frame) for a robot")
    vi.add_argument("--dt", type=float, default=None, help="its frame period (s; default 1/fps)")
    vi.add_argument("--frame", default=None, help="the frame whose path is drawn (default: the end effector)")
    vi.add_argument("--demos-files", nargs="+", default=None, help="demonstrated paths (CSV/NPY, x,y,z in m)")
    from hmmotion._cli_tools import add_drawing_options

    add_drawing_options(vi)
    vi.add_argument("--demos", type=int, default=0, help="demonstrations to record and draw (drawing models)")
    vi.add_argument("--fps", type=float, default=30.0, help="playback frames per second")
    vi.add_argument("--host", default="127.0.0.1", help="address to listen on (0.0.0.0: other machines)")
    vi.add_argument("--port", type=int, default=8080, help="first port to try")
    vi.add_argument("--seconds", type=float, default=None, help="serve this long, then exit (default: until Ctrl-C)")
    vi.add_argument("--screenshot", default=None, help="write a PNG with headless Chromium and exit")
    vi.add_argument("--time", type=float, default=None, help="the time shown first (s)")
    vi.add_argument("--size", default="1024x768", help="screenshot size WIDTHxHEIGHT (pixels)")
    vi.set_defaults(fn=cmd_view)


# ---- headless Chromium --------------------------------------------------------------------------------------------
def find_chromium() -> Optional[str]:
    """The Chromium executable: ``$HMMOTION_CHROMIUM``, or ``chromium``, ``chromium-browser``, ``google-chrome``
    on PATH.

    Returns
    -------
    str or None
        None when there is none.
    """
    env = os.environ.get("HMMOTION_CHROMIUM")
    if env:
        return env if shutil.which(env) else None
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        p = shutil.which(name)
        if p:
            return p
    return None


#: the flags that make WebGL render in a headless Chromium without a GPU (SwiftShader through ANGLE)
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--hide-scrollbars",
    "--no-first-run",
    "--disable-extensions",
    "--mute-audio",
)


def robot_coverage(png: Union[str, Path], color: Sequence[int] = ROBOT_COLOR) -> float:
    """The share of a screenshot's pixels that show ``color`` under some shading.

    A pixel counts when its hue is within 10 degrees of ``color``'s and its saturation and value are both above 0.3
    (shading changes value and saturation much more than hue).

    Parameters
    ----------
    png : str or Path
    color : (int, int, int), default ROBOT_COLOR
        A saturated colour (its own saturation above 0.3).

    Returns
    -------
    float
        In [0, 1].
    """
    from PIL import Image

    with Image.open(png) as im:
        a = np.asarray(im.convert("RGB"), dtype=float).reshape(-1, 3) / 255.0

    def hsv(x):
        mx, mn = x.max(axis=1), x.min(axis=1)
        d = np.where(mx > mn, mx - mn, 1.0)
        r, g, b = x[:, 0], x[:, 1], x[:, 2]
        h = np.where(mx == r, (g - b) / d % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4)) * 60.0
        sat = np.where(mx > 0, (mx - mn) / np.maximum(mx, 1e-12), 0.0)
        return h, sat, mx

    h, sat, val = hsv(a)
    hc = hsv(np.asarray(color, dtype=float).reshape(1, 3) / 255.0)[0][0]
    dh = np.abs((h - hc + 180.0) % 360.0 - 180.0)
    return float(np.mean((dh < 10.0) & (sat > 0.3) & (val > 0.3)))


def screenshot(
    url: str,
    out: Union[str, Path],
    size: Tuple[int, int] = (1024, 768),
    wait_ms: int = 30000,
    chromium: Optional[str] = None,
    timeout: float = 180.0,
    dpi: int = 150,
) -> Path:
    """A PNG of a web page (a viewer's :attr:`MotionViewer.url`) taken by headless Chromium.

    Chromium renders WebGL on the CPU (SwiftShader, :data:`CHROMIUM_FLAGS`); ``--virtual-time-budget`` lets the
    page load, connect to the server and draw before the shot. The PNG is saved with ``dpi`` in its header, like
    every hmmotion figure.

    Parameters
    ----------
    url : str
    out : str or Path
        The PNG file.
    size : (int, int), default (1024, 768)
        Window size, pixels.
    wait_ms : int, default 30000
        Chromium's virtual time budget, ms.
    chromium : str, optional
        The executable; default :func:`find_chromium`.
    timeout : float, default 180
        s of wall time before giving up.
    dpi : int, default 150
        Written into the PNG.

    Returns
    -------
    Path

    Raises
    ------
    InvalidArgumentError
        Naming ``size`` or ``wait_ms``.
    RuntimeError
        Without Chromium, or when it writes no PNG (its last output lines are in the message).
    """
    w, h = (int(v) for v in size)
    if w < 16 or h < 16:
        raise InvalidArgumentError(f"size: expected at least 16 x 16 pixels, got {size!r}")
    if not int(wait_ms) > 0:
        raise InvalidArgumentError(f"wait_ms: expected a positive budget, got {wait_ms!r}")
    exe = chromium or find_chromium()
    if exe is None:
        raise RuntimeError("no Chromium found (apt-get install chromium, or set HMMOTION_CHROMIUM)")
    out = Path(out)
    with tempfile.TemporaryDirectory(prefix="hmmotion-chromium-") as profile:
        shot = Path(profile) / "shot.png"
        cmd = [
            exe,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={w},{h}",
            f"--virtual-time-budget={int(wait_ms)}",
            f"--screenshot={shot}",
            url,
        ]
        env = dict(os.environ)
        env.setdefault("DBUS_SESSION_BUS_ADDRESS", "disabled:")
        log = Path(profile) / "chromium.log"
        # its own process group, output to a file: Debian's launcher is a shell script whose browser child would
        # outlive a plain kill and hold a pipe open
        with open(log, "wb") as f:
            p = subprocess.Popen(
                cmd, stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env, start_new_session=True
            )
            try:
                code = p.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                code = None
            finally:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                p.wait()
        if not shot.is_file():
            tail = "\n".join(log.read_text(errors="replace").strip().splitlines()[-5:])
            what = f"timed out after {timeout:g} s" if code is None else f"exit {code}"
            raise RuntimeError(f"chromium wrote no screenshot ({what}): {tail}")
        from PIL import Image

        with Image.open(shot) as im:
            im.convert("RGB").save(out, dpi=(dpi, dpi))
    return out
