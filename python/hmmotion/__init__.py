"""hmmotion: learn, generate and recognise robot motions from demonstrations with hidden Markov models."""
from hmmotion import _core
from hmmotion._core import InvalidArgumentError, ModelFileError, NumericalError

__version__ = _core.__version__
