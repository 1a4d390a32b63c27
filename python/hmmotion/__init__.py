"""hmmotion: learn, generate and recognise robot motions from demonstrations with hidden Markov models."""
from hmmotion import _core
from hmmotion._core import InvalidArgumentError, ModelFileError, NumericalError
from hmmotion.hmm import GaussianHMM, ConvergenceMonitor
from hmmotion.classifier import HMMClassifier
from hmmotion.trajectory import dynamic_features, feature_layout, mlpg, resample, time_normalize
from hmmotion import metrics, trajectory

__version__ = _core.__version__
