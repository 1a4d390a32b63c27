"""hmmotion: learn, generate and recognise robot motions from demonstrations with hidden Markov models.

Modules: ``hmm`` (Gaussian HMMs), ``classifier``, ``trajectory`` (MLPG, features), ``reference`` and ``scenes``
(seed 000's reference-point-dependent motions), ``control`` (seed 001's particle controller), ``ik`` (constrained
IK, seed 003 sec. IV-D), ``robots`` (URDF robots), ``limits`` (the memory limit), ``metrics``; MuJoCo scenes are
``import hmmotion.sim`` (it imports mujoco).
"""

from hmmotion import _core, control, ik, limits, metrics, robots, trajectory
from hmmotion._base import NotFittedError
from hmmotion._core import InvalidArgumentError, ModelFileError, NumericalError
from hmmotion.affordance import AffordanceModel, SuccessModel
from hmmotion.classifier import HMMClassifier
from hmmotion.generation import MotionGenerator
from hmmotion.hmm import ConvergenceMonitor, GaussianHMM
from hmmotion.movement import ArmActionModel, KeyPointHMM, MovementLibrary
from hmmotion.reference import FrameType, MotionRecognizer, ReferencePointHMM
from hmmotion.scenes import Demonstration, LandmarkScene
from hmmotion.trajectory import (
    StartAdaptedGenerator,
    dynamic_features,
    feature_layout,
    mlpg,
    resample,
    state_frame_counts,
    time_normalize,
)

__version__ = _core.__version__


def __getattr__(name):
    # renamed in 0.2 (CHANGELOG.md): hmmotion.Scene is hmmotion.LandmarkScene
    if name == "Scene":
        import warnings

        warnings.warn("hmmotion.Scene is renamed hmmotion.LandmarkScene", DeprecationWarning, stacklevel=2)
        return LandmarkScene
    raise AttributeError(f"module 'hmmotion' has no attribute {name!r}")
