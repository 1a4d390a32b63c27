"""Drop-in replacements for other libraries' classes, running on hmmotion's compiled core.

``hmmotion.compat.hmmlearn.GaussianHMM``: hmmlearn's ``GaussianHMM`` (constructor, attributes, shapes and
meanings, ``init_params`` / ``params``, priors, ``monitor_``) on hmmotion's C++ forward-backward, Viterbi and
Baum-Welch (docs/notes/compat.md).
"""

__all__ = ["hmmlearn"]
