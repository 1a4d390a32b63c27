"""Seed 002 sec. 4.3.1: stereo markerless human motion capture by a particle filter (seed 002 eq. 4.1).

The pieces, from the scene to the estimate:

- :func:`upper_body_model`: the 8-DOF upper body (torso and head fixed; per arm shoulder elevation, abduction and
  twist as three hinges and the elbow hinge; C++ ``perception::UpperBodyModel``), its geometry read from the DeepMimic
  humanoid (``pybullet_data/humanoid/humanoid.urdf`` at DeepMimic's scale 0.25) when pybullet is installed;
- :func:`human_mjcf` / :class:`StereoRig`: the same body as MJCF (capsule limbs, skin-coloured hands and head) and a
  calibrated stereo pair at eye distance, 320 x 240, rendered offscreen (EGL); :meth:`StereoRig.calibration` comes
  from the MuJoCo cameras;
- :func:`deepmimic_arm_angles` (the DeepMimic clips' arms mapped onto the model: ground truth) and
  :func:`reach_motion` (scripted reaches);
- :class:`MarkerlessTracker`: images in, configuration out. It sees only the two images and the calibration: the
  cues (gradient image, skin blobs, triangulated hands and head) and the particle filter run in C++
  (``hmmotion._core.perception``).

Conventions: body axes x forward, y to the person's left, z up; the person stands at the origin facing +x and the
cameras look back along -x. Configuration order (radians): left elevation, abduction, twist, elbow, then the same for
the right arm. Details and measurements: docs/notes/perception.md.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
import mujoco  # noqa: E402

from hmmotion._core import InvalidArgumentError  # noqa: E402
from hmmotion._core import perception as _P  # noqa: E402

__all__ = [
    "N_DOF",
    "JOINT_NAMES",
    "upper_body_model",
    "human_mjcf",
    "StereoRig",
    "deepmimic_arm_angles",
    "reach_motion",
    "MarkerlessTracker",
    "arm_angles_from_rotation",
    "arm_rotation",
    "upper_body_urdf",
    "upper_body_robot",
]

N_DOF = _P.N_DOF
#: configuration order of the 8 DOF
JOINT_NAMES = (
    "l_elevation",
    "l_abduction",
    "l_twist",
    "l_elbow",
    "r_elevation",
    "r_abduction",
    "r_twist",
    "r_elbow",
)
SKIN_RGBA = (0.90, 0.62, 0.48, 1.0)
SHIRT_RGBA = (0.15, 0.25, 0.60, 1.0)
# DeepMimic's y-up axes (x forward, y up, z to the right) to the body axes (x forward, y left, z up)
_C = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_SCALE = 0.25  # DeepMimic loads humanoid.urdf at this scale
_PELVIS_HEIGHT = 1.0  # m, the root joint above the floor


def _humanoid_urdf() -> Optional[Path]:
    try:
        import pybullet_data
    except ImportError:
        return None
    p = Path(pybullet_data.getDataPath()) / "humanoid" / "humanoid.urdf"
    return p if p.is_file() else None


def _geometry() -> Dict[str, Any]:
    """Joint offsets and collision sizes of humanoid.urdf in body axes (m), or the C++ defaults (the same numbers)."""
    path = _humanoid_urdf()
    if path is None:
        return {}
    text = path.read_text(errors="replace")
    root = ET.fromstring(text[: text.rindex("</robot>") + len("</robot>")])  # the file ends in stray bytes

    def off(joint):
        j = root.find(f"joint[@name='{joint}']")
        return _C @ (np.array([float(x) for x in j.find("origin").get("xyz").split()]) * _SCALE)

    def geom(link):
        g = root.find(f"link[@name='{link}']/collision")
        o = _C @ (np.array([float(x) for x in g.find("origin").get("xyz").split()]) * _SCALE)
        shape = g.find("geometry")[0]
        return o, float(shape.get("radius")) * _SCALE

    pelvis = np.array([0.0, 0.0, _PELVIS_HEIGHT])
    chest = pelvis + off("chest")
    neck = chest + off("neck")
    head_off, head_r = geom("neck")
    _, ru = geom("right_shoulder")
    _, rf = geom("right_elbow")
    _, rh = geom("right_wrist")
    chest_off, chest_r = geom("chest")
    root_off, root_r = geom("root")
    return {
        "shoulder_left": chest + off("left_shoulder"),
        "shoulder_right": chest + off("right_shoulder"),
        "head": neck + head_off,
        "head_radius": head_r,
        "upper_arm_length": float(np.linalg.norm(off("right_elbow"))),
        "forearm_length": float(np.linalg.norm(off("right_wrist"))),
        "upper_arm_radius": ru,
        "forearm_radius": rf,
        "hand_radius": rh,
        "_chest": (chest + chest_off, chest_r),
        "_pelvis": (pelvis + root_off, root_r),
    }


def upper_body_model() -> _P.UpperBodyModel:
    """The 8-DOF upper body with the DeepMimic humanoid's geometry.

    Returns
    -------
    hmmotion._core.perception.UpperBodyModel
        Shoulder and head positions (m, body axes), segment lengths and radii, joint limits (rad). Without pybullet
        the C++ defaults, which are the same numbers.
    """
    m = _P.UpperBodyModel()
    for k, v in _geometry().items():
        if not k.startswith("_"):
            setattr(m, k, v)
    m.validate()
    return m


def upper_body_urdf(model=None) -> str:
    """The upper body as a URDF document, for the robot layer (``hmmotion.robots.Robot``).

    Same geometry and joint limits as `model` (and so as :func:`human_mjcf` and the C++ chain): a fixed ``torso``
    link at the world origin; per arm (``l``, ``r``) a fixed joint to ``{side}_shoulder`` at the shoulder centre,
    then the revolute joints ``{side}_elevation`` (axis -y), ``{side}_abduction`` (σ x), ``{side}_twist`` (σ z) into
    ``{side}_upper_arm``, ``{side}_elbow`` (axis -y, origin (0, 0, -upper_arm_length)) into ``{side}_forearm`` and a
    fixed joint to ``{side}_hand`` at (0, 0, -forearm_length); a fixed ``head`` link at the head centre. The
    revolute joints are in :data:`JOINT_NAMES` order, so q (8) is the tracker's configuration s. Links carry a small
    nominal inertia (0.1 kg; the model has no masses): only kinematics is meant.

    Parameters
    ----------
    model : UpperBodyModel, optional
        Default :func:`upper_body_model`.

    Returns
    -------
    str
    """
    m = model if model is not None else upper_body_model()

    def _vx(x) -> str:  # full precision (repr), so the robot layer's FK equals the C++ chain to rounding
        return " ".join(repr(float(a)) for a in np.ravel(x))

    lo, hi = np.asarray(m.lower), np.asarray(m.upper)
    inertial = (
        '<inertial><origin xyz="0 0 0"/><mass value="0.1"/>'
        '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
    )

    def link(name: str) -> str:
        return f'  <link name="{name}">{inertial}</link>\n'

    def fixed(name: str, parent: str, child: str, xyz) -> str:
        return (
            f'  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_vx(xyz)}" rpy="0 0 0"/></joint>\n'
        )

    def revolute(i: int, parent: str, child: str, xyz, axis) -> str:
        return (
            f'  <joint name="{JOINT_NAMES[i]}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_vx(xyz)}" rpy="0 0 0"/><axis xyz="{_vx(axis)}"/>'
            f'<limit lower="{float(lo[i])!r}" upper="{float(hi[i])!r}" effort="100" velocity="10"/></joint>\n'
        )

    out = ['<?xml version="1.0"?>\n<robot name="hmmotion_upper_body">\n', link("torso"), link("head")]
    out.append(fixed("neck", "torso", "head", m.head))
    for k, (side, shoulder, sg) in enumerate((("l", m.shoulder_left, 1.0), ("r", m.shoulder_right, -1.0))):
        i = 4 * k
        chain = [f"{side}_shoulder", f"{side}_elevation_link", f"{side}_abduction_link", f"{side}_upper_arm"]
        chain += [f"{side}_forearm", f"{side}_hand"]
        out += [link(n) for n in chain]
        out.append(fixed(f"{side}_shoulder_mount", "torso", chain[0], shoulder))
        out.append(revolute(i, chain[0], chain[1], (0, 0, 0), (0, -1, 0)))
        out.append(revolute(i + 1, chain[1], chain[2], (0, 0, 0), (sg, 0, 0)))
        out.append(revolute(i + 2, chain[2], chain[3], (0, 0, 0), (0, 0, sg)))
        out.append(revolute(i + 3, chain[3], chain[4], (0, 0, -m.upper_arm_length), (0, -1, 0)))
        out.append(fixed(f"{side}_wrist", chain[4], chain[5], (0, 0, -m.forearm_length)))
    out.append("</robot>\n")
    return "".join(out)


def upper_body_robot(model=None, path: Optional[os.PathLike] = None):
    """The upper body loaded into the robot layer (``hmmotion.robots.Robot``, Pinocchio) from :func:`upper_body_urdf`.

    Parameters
    ----------
    model : UpperBodyModel, optional
        Default :func:`upper_body_model`.
    path : path-like, optional
        Where the URDF is written (kept); default a temporary file, removed after loading.

    Returns
    -------
    hmmotion.robots.Robot
        nq = nv = 8 in :data:`JOINT_NAMES` order; frames ``{l,r}_shoulder``, ``{l,r}_forearm`` (elbow),
        ``{l,r}_hand`` (hand centre), ``head``.
    """
    import tempfile

    from hmmotion.robots import Robot

    text = upper_body_urdf(model)
    if path is not None:
        Path(path).write_text(text)
        return Robot(str(path))
    fd, tmp = tempfile.mkstemp(suffix=".urdf", prefix="hmmotion_upper_body_")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        return Robot(tmp)
    finally:
        os.unlink(tmp)


def _torso(model) -> Tuple[Tuple[np.ndarray, float], Tuple[np.ndarray, float]]:
    g = _geometry()
    if "_chest" in g:
        return g["_chest"], g["_pelvis"]
    return (np.array([0.0, 0.0, 1.356]), 0.11), (np.array([0.0, 0.0, 1.07]), 0.09)


def _v(x) -> str:
    return " ".join(f"{float(a):.6g}" for a in np.ravel(x))


def human_mjcf(
    model=None,
    *,
    baseline: float = 0.065,
    distance: float = 1.5,
    camera_height: float = 1.4,
    fovy: float = 45.0,
    width: int = 320,
    height: int = 240,
) -> str:
    """The upper body and a stereo pair as an MJCF document.

    Parameters
    ----------
    model : UpperBodyModel, optional
        Default :func:`upper_body_model`.
    baseline : float, default 0.065
        Distance between the two cameras (m): human eye distance.
    distance : float, default 1.5
        The cameras' distance in front of the body (m, along +x).
    camera_height : float, default 1.4
        m above the floor.
    fovy : float, default 45
        Vertical field of view (deg).
    width, height : int, default 320, 240
        Image size (pixels).

    Returns
    -------
    str
        MJCF with joints named as :data:`JOINT_NAMES`, cameras ``left`` and ``right`` (the left one at -y: the
        viewer's left when facing the person), geoms ``l_hand``, ``r_hand``, ``head`` in the skin colour.
    """
    m = model if model is not None else upper_body_model()
    (chest, chest_r), (pelvis, pelvis_r) = _torso(m)
    Lu, Lf = m.upper_arm_length, m.forearm_length

    def arm(side: str, shoulder, sg: int) -> str:
        return f"""
    <body name="{side}_upper_arm" pos="{_v(shoulder)}">
      <joint name="{side}_elevation" type="hinge" axis="0 -1 0"/>
      <joint name="{side}_abduction" type="hinge" axis="{sg} 0 0"/>
      <joint name="{side}_twist" type="hinge" axis="0 0 {sg}"/>
      <geom name="{side}_upper_arm" type="capsule" fromto="0 0 0 0 0 {-Lu:.6g}" size="{m.upper_arm_radius:.6g}"
            material="shirt"/>
      <body name="{side}_forearm" pos="0 0 {-Lu:.6g}">
        <joint name="{side}_elbow" type="hinge" axis="0 -1 0"/>
        <geom name="{side}_forearm" type="capsule" fromto="0 0 0 0 0 {-(Lf - m.hand_radius):.6g}"
              size="{m.forearm_radius:.6g}"
              material="shirt"/>
        <geom name="{side}_hand" type="sphere" pos="0 0 {-Lf:.6g}" size="{m.hand_radius:.6g}" material="skin"/>
      </body>
    </body>"""

    cam = "0 1 0 0 0 1"  # image right = +y (the person's left), image up = +z: looking along -x
    return f"""<mujoco model="hmmotion_upper_body">
  <compiler angle="radian"/>
  <visual>
    <global offwidth="{width}" offheight="{height}"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>
  <asset>
    <material name="skin" rgba="{_v(SKIN_RGBA)}" specular="0" shininess="0"/>
    <material name="shirt" rgba="{_v(SHIRT_RGBA)}" specular="0" shininess="0"/>
    <material name="trousers" rgba="0.22 0.22 0.26 1" specular="0"/>
    <material name="backdrop" rgba="0.55 0.55 0.55 1" specular="0"/>
  </asset>
  <worldbody>
    <light directional="true" pos="2 0 3" dir="-0.6 0 -1" diffuse="0.3 0.3 0.3" specular="0 0 0"/>
    <geom name="floor" type="plane" size="4 4 0.1" material="backdrop"/>
    <geom name="backdrop" type="box" pos="-1.5 0 1.5" size="0.02 4 1.5" material="backdrop"/>
    <body name="torso">
      <geom name="pelvis" type="sphere" pos="{_v(pelvis)}" size="{pelvis_r:.6g}" material="trousers"/>
      <geom name="chest" type="sphere" pos="{_v(chest)}" size="{chest_r:.6g}" material="shirt"/>
      <geom name="head" type="sphere" pos="{_v(m.head)}" size="{m.head_radius:.6g}" material="skin"/>
    </body>{arm("l", m.shoulder_left, 1)}{arm("r", m.shoulder_right, -1)}
    <camera name="left" pos="{distance:.6g} {-baseline / 2:.6g} {camera_height:.6g}" xyaxes="{cam}" fovy="{fovy:.6g}"/>
    <camera name="right" pos="{distance:.6g} {baseline / 2:.6g} {camera_height:.6g}" xyaxes="{cam}" fovy="{fovy:.6g}"/>
  </worldbody>
</mujoco>
"""


def _camera(mjm, mjd, name: str, width: int, height: int):
    """A C++ Camera from MuJoCo camera `name` (mj_forward must have run)."""
    i = mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_CAMERA, name)
    f = 0.5 * height / np.tan(np.radians(mjm.cam_fovy[i]) / 2)
    R_mj = mjd.cam_xmat[i].reshape(3, 3)  # columns: the camera's x, y, z axes in world (it looks along -z)
    R = np.diag([1.0, -1.0, -1.0]) @ R_mj.T  # OpenCV axes: x right, y down, z forward
    c = _P.Camera()
    c.width, c.height = width, height
    c.fx = c.fy = float(f)
    c.cx, c.cy = width / 2.0, height / 2.0
    c.R = R
    c.t = -R @ mjd.cam_xpos[i]
    return c


class StereoRig:
    """The upper body in MuJoCo with a calibrated stereo pair, rendered offscreen.

    Parameters
    ----------
    model : UpperBodyModel, optional
        Default :func:`upper_body_model`.
    baseline, distance, camera_height, fovy, width, height
        As :func:`human_mjcf`.

    Attributes
    ----------
    body : UpperBodyModel
    mjmodel, mjdata : mujoco.MjModel, mujoco.MjData
    calibration : hmmotion._core.perception.StereoCalibration
        From the MuJoCo cameras (intrinsics from fovy and the image size, extrinsics from their poses).
    """

    def __init__(
        self,
        model=None,
        *,
        baseline: float = 0.065,
        distance: float = 1.5,
        camera_height: float = 1.4,
        fovy: float = 45.0,
        width: int = 320,
        height: int = 240,
    ):
        self.body = model if model is not None else upper_body_model()
        self.width, self.height = int(width), int(height)
        self.xml = human_mjcf(
            self.body,
            baseline=baseline,
            distance=distance,
            camera_height=camera_height,
            fovy=fovy,
            width=self.width,
            height=self.height,
        )
        self.mjmodel = mujoco.MjModel.from_xml_string(self.xml)
        self.mjdata = mujoco.MjData(self.mjmodel)
        self._qadr = np.array(
            [
                self.mjmodel.jnt_qposadr[mujoco.mj_name2id(self.mjmodel, mujoco.mjtObj.mjOBJ_JOINT, n)]
                for n in JOINT_NAMES
            ]
        )
        # cameras are placed by mj_forward (mj_kinematics alone leaves them at the origin)
        mujoco.mj_forward(self.mjmodel, self.mjdata)
        self.calibration = _P.StereoCalibration(
            _camera(self.mjmodel, self.mjdata, "left", self.width, self.height),
            _camera(self.mjmodel, self.mjdata, "right", self.width, self.height),
        )
        self._renderer: Optional[mujoco.Renderer] = None

    def set_configuration(self, s) -> None:
        """Pose the body at configuration `s` (8 joint angles, rad) and run mj_forward."""
        s = np.asarray(s, dtype=float).reshape(-1)
        if s.shape != (N_DOF,) or not np.all(np.isfinite(s)):
            raise InvalidArgumentError(f"s: expected {N_DOF} finite joint angles, got shape {s.shape}")
        self.mjdata.qpos[self._qadr] = s
        mujoco.mj_forward(self.mjmodel, self.mjdata)

    def _r(self) -> mujoco.Renderer:
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.mjmodel, self.height, self.width)
        return self._renderer

    def render(self, s) -> Tuple[np.ndarray, np.ndarray]:
        """The stereo pair (left, right), each height x width x 3 uint8, of configuration `s`."""
        self.set_configuration(s)
        r = self._r()
        out = []
        for cam in ("left", "right"):
            r.update_scene(self.mjdata, camera=cam)
            out.append(r.render().copy())
        return out[0], out[1]

    def segmentation(self, s) -> Tuple[np.ndarray, np.ndarray]:
        """Per-pixel geom ids (height x width, -1 = background) of both cameras at configuration `s`."""
        self.set_configuration(s)
        r = self._r()
        r.enable_segmentation_rendering()
        try:
            out = []
            for cam in ("left", "right"):
                r.update_scene(self.mjdata, camera=cam)
                seg = r.render()
                ids = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
                out.append(ids.copy())
        finally:
            r.disable_segmentation_rendering()
        return out[0], out[1]

    def geom_id(self, name: str) -> int:
        return int(mujoco.mj_name2id(self.mjmodel, mujoco.mjtObj.mjOBJ_GEOM, name))

    def body_positions(self, s) -> Dict[str, np.ndarray]:
        """MuJoCo's positions of the elbows and hands (2 x 3, left first) at `s` (a cross-check of f(s))."""
        self.set_configuration(s)
        d = self.mjdata

        def g(n):
            return d.geom_xpos[self.geom_id(n)].copy()

        return {
            "elbow": np.array([d.xpos[self.mjmodel.body(f"{a}_forearm").id] for a in "lr"]),
            "hand": np.array([g("l_hand"), g("r_hand")]),
        }

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def arm_rotation(e: float, a: float, t: float, sign: int) -> np.ndarray:
    """The upper arm's rotation Ry(-e) Rx(σ a) Rz(σ t) (σ = +1 left arm, -1 right arm)."""
    return _ry(-e) @ _rx(sign * a) @ _rz(sign * t)


def arm_angles_from_rotation(R: np.ndarray, sign: int) -> Tuple[float, float, float]:
    """(elevation, abduction, twist) with arm_rotation(...) == R, abduction in [-90, 90] deg."""
    # R = Ry(α) Rx(β) Rz(γ) with α = -e, β = σ a, γ = σ t
    beta = np.arcsin(np.clip(-R[1, 2], -1.0, 1.0))
    alpha = np.arctan2(R[0, 2], R[2, 2])
    gamma = np.arctan2(R[1, 0], R[1, 1])
    return float(-alpha), float(sign * beta), float(sign * gamma)


def _quat_to_matrix(q) -> np.ndarray:  # w x y z
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


#: DeepMimic frame columns: (shoulder quaternion w x y z, elbow angle) per arm, left first
_DM_COLUMNS = ((39, 43), (25, 29))


def deepmimic_arm_angles(frames: np.ndarray, model=None) -> np.ndarray:
    """The arms of DeepMimic clip frames as configurations of the upper body (ground truth).

    The shoulder rotations (relative to the chest) are turned from DeepMimic's y-up axes into the body axes and
    decomposed into elevation, abduction and twist; the elbow angle is kept; the root, chest and neck are dropped (the
    model's torso does not move). Angles outside the model's joint limits are clamped (the rendered pose is then the
    clamped one, so the truth is what the images show).

    Parameters
    ----------
    frames : ndarray, shape (T, 44)
        DeepMimic frames (``hmmotion.experiments.mocap_association.load_clips``).
    model : UpperBodyModel, optional

    Returns
    -------
    ndarray, shape (T, 8)
    """
    F = np.asarray(frames, dtype=float)
    if F.ndim != 2 or F.shape[1] < 44:
        raise InvalidArgumentError(f"frames: expected a (T, 44) array of DeepMimic frames, got shape {F.shape}")
    m = model if model is not None else upper_body_model()
    out = np.empty((len(F), N_DOF))
    for arm, (qc, ec) in enumerate(_DM_COLUMNS):
        sign = 1 if arm == 0 else -1
        for t, f in enumerate(F):
            R = _C @ _quat_to_matrix(f[qc : qc + 4]) @ _C.T
            out[t, 4 * arm : 4 * arm + 3] = arm_angles_from_rotation(R, sign)
            out[t, 4 * arm + 3] = f[ec]
    return np.clip(out, np.asarray(m.lower), np.asarray(m.upper))


def reach_motion(
    n_frames: int = 75,
    *,
    arm: str = "right",
    target: Optional[Any] = None,
    hold: float = 0.2,
    random_state: Optional[int] = 0,
) -> np.ndarray:
    """A scripted reach: rest -> a reaching pose -> rest, minimum-jerk in joint space.

    Parameters
    ----------
    n_frames : int, default 75
        Frames (3 s at 25 Hz).
    arm : {"right", "left", "both"}
    target : sequence of 4 floats, optional
        The reaching arm's (elevation, abduction, twist, elbow) in rad; default drawn at random (forward and
        sideways reaches with a bent elbow).
    hold : float, default 0.2
        Fraction of the frames spent at the target.
    random_state : int or None

    Returns
    -------
    ndarray, shape (n_frames, 8)
    """
    if arm not in ("right", "left", "both"):
        raise InvalidArgumentError(f"arm: expected 'right', 'left' or 'both', got {arm!r}")
    if int(n_frames) < 4:
        raise InvalidArgumentError(f"n_frames: expected >= 4, got {n_frames}")
    rng = np.random.default_rng(random_state)
    rest = np.array([0.1, 0.1, 0.0, 0.3] * 2)
    if target is None:
        tgt = np.array([rng.uniform(0.6, 1.7), rng.uniform(0.0, 0.8), rng.uniform(-0.6, 0.6), rng.uniform(0.3, 1.6)])
    else:
        tgt = np.asarray(target, dtype=float).reshape(4)
    goal = rest.copy()
    if arm in ("left", "both"):
        goal[:4] = tgt
    if arm in ("right", "both"):
        goal[4:] = tgt
    n = int(n_frames)
    n_hold = int(round(hold * n))
    n_go = (n - n_hold) // 2
    n_back = n - n_hold - n_go

    def mj(k):  # minimum-jerk profile 0 -> 1 over k frames
        x = np.linspace(0.0, 1.0, k)
        return 10 * x**3 - 15 * x**4 + 6 * x**5

    prof = np.concatenate([mj(n_go), np.ones(n_hold), 1 - mj(n_back)])
    return rest + prof[:, None] * (goal - rest)


class MarkerlessTracker:
    """Seed 002 sec. 4.3.1's tracker: a stereo pair in, the configuration of the upper body out.

    It sees nothing but the two images and the calibration: :meth:`update` takes the images, extracts the cues
    (gradient image, skin blobs triangulated to c_i) and runs one frame of the particle filter (seed 002 eq. 4.1
    weights, weighted-mean estimate), all in C++ with the GIL released.

    Parameters
    ----------
    calibration : StereoCalibration
        The two cameras (:attr:`StereoRig.calibration`); required.
    model : UpperBodyModel, optional
        Default :func:`upper_body_model`.
    n_particles : int, default 500
    n_layers : int, default 1
        Annealing layers per frame (1: the paper's filter).
    cues : {"both", "distance", "gradient"}
        Which terms of seed 002 eq. 4.1 are used.
    sigma_d : float, default 0.03
        σ_d (m).
    sigma_g : float, default 0.15
        σ_g.
    hands : {"labeled", "best"}
        The literal labelled distance term, or the cheaper of the two hand pairings (when the hands cross).
    diffusion : sequence of 8 floats, optional
        Standard deviation of the Gaussian diffusion per DOF (rad).
    redraw : float, default 0
        Recovery (ours; 0 = the paper's filter): the fraction of particles that have one arm re-drawn each frame from
        the poses consistent with that arm's triangulated hand (C++ ``TrackerSettings.redraw_fraction``), in [0, 0.5].
    n_threads : int, default 1
    random_state : int, default 0

    Raises
    ------
    InvalidArgumentError
        Naming ``calibration`` (missing or invalid) or the parameter.
    """

    def __init__(
        self,
        calibration=None,
        *,
        model=None,
        n_particles: int = 500,
        n_layers: int = 1,
        cues: str = "both",
        sigma_d: float = 0.03,
        sigma_g: float = 0.15,
        hands: str = "labeled",
        diffusion: Optional[Sequence[float]] = None,
        redraw: float = 0.0,
        n_threads: int = 1,
        random_state: int = 0,
    ):
        if calibration is None or not isinstance(calibration, _P.StereoCalibration):
            raise InvalidArgumentError(
                f"calibration: expected a StereoCalibration (e.g. StereoRig(...).calibration), got {calibration!r}"
            )
        if cues not in ("both", "distance", "gradient"):
            raise InvalidArgumentError(f"cues: expected 'both', 'distance' or 'gradient', got {cues!r}")
        if hands not in ("labeled", "best"):
            raise InvalidArgumentError(f"hands: expected 'labeled' or 'best', got {hands!r}")
        self.calibration = calibration
        self.model = model if model is not None else upper_body_model()
        st = _P.TrackerSettings()
        st.n_particles = int(n_particles)
        st.n_layers = int(n_layers)
        st.n_threads = int(n_threads)
        st.seed = int(random_state)
        st.redraw_fraction = float(redraw)
        if diffusion is not None:
            st.sigma = np.asarray(diffusion, dtype=float)
        lk = st.likelihood
        lk.sigma_d, lk.sigma_g = float(sigma_d), float(sigma_g)
        lk.use_distance = cues in ("both", "distance")
        lk.use_gradient = cues in ("both", "gradient")
        lk.hands = _P.HandAssignment.Best if hands == "best" else _P.HandAssignment.Labeled
        st.likelihood = lk
        self.settings = st
        self.random_state = int(random_state)
        self.redraw = float(redraw)
        self._t = _P.ParticleTracker(self.model, calibration, st)
        self.reset()

    def reset(self, s0=None, spread: float = 1.0) -> None:
        """Particles around `s0` (8 angles; default the arms hanging) with `spread` x the diffusion."""
        s = np.asarray(s0, dtype=float) if s0 is not None else np.array([0.1, 0.1, 0.0, 0.3] * 2)
        self._t.reset(s, float(spread), self.random_state)

    def update(self, left: np.ndarray, right: np.ndarray) -> Dict[str, Any]:
        """One frame from the stereo pair (each H x W x 3 uint8, the calibration's size).

        Returns
        -------
        dict
            ``estimate`` (8), ``hand``/``elbow``/``shoulder`` (2 x 3, left first, m), ``head`` (3), the cues ``c``
            (3 x 3) and ``found`` (3), ``ess``, ``max_log_weight``, ``frame``.
        """
        return self._t.update(left, right)

    def track(self, pairs) -> np.ndarray:
        """Estimates (T, 8) for a sequence of (left, right) pairs."""
        return np.array([self.update(l, r)["estimate"] for l, r in pairs])

    @property
    def particles(self) -> np.ndarray:
        return self._t.particles

    @property
    def weights(self) -> np.ndarray:
        return self._t.weights

    def gradient(self, image: int = 0) -> np.ndarray:
        """The last frame's gradient image (0 left, 1 right)."""
        return self._t.gradient(image)
