"""
Seed 002 sec. 4.3.1: stereo markerless motion capture (cpp/include/hmmotion/perception)
"""

from __future__ import annotations
import numpy
import numpy.typing
import typing

__all__: list[str] = [
    "Camera",
    "CueSettings",
    "HandAssignment",
    "LikelihoodSettings",
    "N_DOF",
    "ParticleTracker",
    "StereoCalibration",
    "TrackerSettings",
    "UpperBodyModel",
    "contour_points",
    "forward_kinematics",
    "gradient_image",
    "likelihood_terms",
    "skin_blobs",
    "stereo_cues",
    "triangulate",
]

class Camera:
    """
    A calibrated pinhole camera: x_cam = R p + t, u = fx x/z + cx, v = fy y/z + cy
    """
    def __init__(self) -> None: ...
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        the optical centre (3), world
        """
    def project(self, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Any:
        """
        (u, v) of world point p (3), or None behind the camera
        """
    @property
    def R(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        (3, 3) world -> camera rotation
        """
    @R.setter
    def R(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None: ...
    @property
    def cx(self) -> float: ...
    @cx.setter
    def cx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def cy(self) -> float: ...
    @cy.setter
    def cy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def fx(self) -> float: ...
    @fx.setter
    def fx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def fy(self) -> float: ...
    @fy.setter
    def fy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def height(self) -> int: ...
    @height.setter
    def height(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def t(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3) world -> camera translation, m
        """
    @t.setter
    def t(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...
    @property
    def width(self) -> int: ...
    @width.setter
    def width(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class StereoCalibration:
    """
    Two calibrated cameras of the same image size
    """

    left: Camera
    right: Camera
    @typing.overload
    def __init__(self) -> None: ...
    @typing.overload
    def __init__(self, left: Camera, right: Camera) -> None: ...
    def validate(self) -> None: ...

class UpperBodyModel:
    """
    The 8-DOF upper body (cpp/include/hmmotion/perception/body_model.hpp)
    """
    def __init__(self) -> None: ...
    def validate(self) -> None: ...
    @property
    def forearm_length(self) -> float: ...
    @forearm_length.setter
    def forearm_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def forearm_radius(self) -> float: ...
    @forearm_radius.setter
    def forearm_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def hand_radius(self) -> float: ...
    @hand_radius.setter
    def hand_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def head(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @head.setter
    def head(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...
    @property
    def head_radius(self) -> float: ...
    @head_radius.setter
    def head_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        (8) joint lower limits, rad
        """
    @lower.setter
    def lower(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[8, 1]"]) -> None: ...
    @property
    def shoulder_left(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @shoulder_left.setter
    def shoulder_left(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...
    @property
    def shoulder_right(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]: ...
    @shoulder_right.setter
    def shoulder_right(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None: ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        (8) joint upper limits, rad
        """
    @upper.setter
    def upper(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[8, 1]"]) -> None: ...
    @property
    def upper_arm_length(self) -> float: ...
    @upper_arm_length.setter
    def upper_arm_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def upper_arm_radius(self) -> float: ...
    @upper_arm_radius.setter
    def upper_arm_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class CueSettings:
    """
    Options of the image cues (C++ perception::CueSettings)
    """
    def __init__(self) -> None: ...
    def validate(self) -> None: ...
    @property
    def gradient_threshold(self) -> float: ...
    @gradient_threshold.setter
    def gradient_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def head_gate(self) -> float: ...
    @head_gate.setter
    def head_gate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def max_ray_gap(self) -> float: ...
    @max_ray_gap.setter
    def max_ray_gap(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def max_row_difference(self) -> float: ...
    @max_row_difference.setter
    def max_row_difference(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def min_blob_pixels(self) -> int: ...
    @min_blob_pixels.setter
    def min_blob_pixels(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def reach_margin(self) -> float: ...
    @reach_margin.setter
    def reach_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def smooth_radius(self) -> int: ...
    @smooth_radius.setter
    def smooth_radius(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...

class HandAssignment:
    """
    Members:

      Labeled

      Best
    """

    Best: typing.ClassVar[HandAssignment]
    Labeled: typing.ClassVar[HandAssignment]
    __members__: typing.ClassVar[dict[str, HandAssignment]]
    @typing.overload
    def __eq__(self, other: HandAssignment) -> bool: ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool: ...
    def __getstate__(self) -> int: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __int__(self) -> int: ...
    @typing.overload
    def __ne__(self, other: HandAssignment) -> bool: ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool: ...
    def __repr__(self) -> str: ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    def __str__(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class LikelihoodSettings:
    """
    Options of seed 002 eq. 4.1 (C++ LikelihoodSettings)
    """

    hands: HandAssignment
    use_distance: bool
    use_gradient: bool
    def __init__(self) -> None: ...
    def validate(self) -> None: ...
    @property
    def circle_samples(self) -> int: ...
    @circle_samples.setter
    def circle_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def edge_samples(self) -> int: ...
    @edge_samples.setter
    def edge_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def sigma_d(self) -> float:
        """
        σ_d, m
        """
    @sigma_d.setter
    def sigma_d(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def sigma_g(self) -> float:
        """
        σ_g
        """
    @sigma_g.setter
    def sigma_g(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...

class TrackerSettings:
    """
    Options of the particle tracker (C++ TrackerSettings)
    """

    cues: CueSettings
    likelihood: LikelihoodSettings
    def __init__(self) -> None: ...
    def validate(self) -> None: ...
    @property
    def layer_beta(self) -> float: ...
    @layer_beta.setter
    def layer_beta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def layer_sigma_factor(self) -> float: ...
    @layer_sigma_factor.setter
    def layer_sigma_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def n_layers(self) -> int: ...
    @n_layers.setter
    def n_layers(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def n_particles(self) -> int: ...
    @n_particles.setter
    def n_particles(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def n_threads(self) -> int: ...
    @n_threads.setter
    def n_threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def redraw_fraction(self) -> float:
        """
        recovery: fraction of particles with one arm re-drawn from its triangulated hand per frame (0 off)
        """
    @redraw_fraction.setter
    def redraw_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None: ...
    @property
    def seed(self) -> int: ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None: ...
    @property
    def sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (8) diffusion std per DOF (rad) or empty
        """
    @sigma.setter
    def sigma(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None: ...

class ParticleTracker:
    """
    Seed 002 sec. 4.3.1's particle filter in configuration space (C++ ParticleTracker)
    """
    def __init__(self, model: UpperBodyModel, calibration: StereoCalibration, settings: TrackerSettings) -> None: ...
    def gradient(self, image: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
        """
        the last update()'s gradient image (H x W)
        """
    def reset(
        self,
        s0: typing.Any,
        spread: typing.SupportsFloat | typing.SupportsIndex,
        seed: typing.SupportsInt | typing.SupportsIndex,
    ) -> None: ...
    def step(
        self, gradient_left: typing.Any, gradient_right: typing.Any, c: typing.Any
    ) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        one frame from precomputed cues; returns the estimate (8)
        """
    def update(self, left: typing.Any, right: typing.Any) -> dict:
        """
        one frame from the two RGB images (H x W x 3 uint8): a dict with estimate (8), hand/elbow/shoulder (2 x 3), head (3), c (3 x 3), found (3), ess, max_log_weight, frame
        """
    @property
    def particles(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]: ...
    @property
    def weights(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]: ...

def contour_points(
    model: UpperBodyModel, calibration: StereoCalibration, s: typing.Any, settings: LikelihoodSettings = ...
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    the projected contour points of s: (M, 3) of u, v, image (0 left, 1 right)
    """

def forward_kinematics(model: UpperBodyModel, s: typing.Any) -> dict:
    """
    f(s): dict of shoulder, elbow, hand (2 x 3 each, left first) and head (3)
    """

def gradient_image(rgb: typing.Any, settings: CueSettings = ...) -> numpy.typing.NDArray[numpy.float32]:
    """
    the smoothed gradient image (H x W, float32 in [0, 1])
    """

def likelihood_terms(
    model: UpperBodyModel,
    calibration: StereoCalibration,
    gradient_left: typing.Any,
    gradient_right: typing.Any,
    c: typing.Any,
    s: typing.Any,
    settings: LikelihoodSettings = ...,
) -> tuple[float, float, int, float]:
    """
    seed 002 eq. 4.1 at s: (Σ d_i (m^2), 1 - mean g, M_g, log p(z|s) up to its constant)
    """

def skin_blobs(
    rgb: typing.Any, settings: CueSettings = ...
) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    skin blobs, largest first: (n, 3) of u, v, pixels
    """

def stereo_cues(
    left: typing.Any,
    right: typing.Any,
    calibration: StereoCalibration,
    model: UpperBodyModel,
    settings: CueSettings = ...,
) -> tuple:
    """
    (c (3 x 3: left hand, right hand, head; zero rows when not found), found (3))
    """

def triangulate(
    calibration: StereoCalibration,
    ul: typing.SupportsFloat | typing.SupportsIndex,
    vl: typing.SupportsFloat | typing.SupportsIndex,
    ur: typing.SupportsFloat | typing.SupportsIndex,
    vr: typing.SupportsFloat | typing.SupportsIndex,
) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], float]:
    """
    (point (3), gap (m)): the midpoint of the two pixels' rays
    """

N_DOF: int
