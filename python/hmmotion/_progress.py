"""One progress-bar policy for the learners, grids and experiments (tqdm): shown when asked for (``verbose=True``,
``--progress``) and stderr is a terminal; never in pipes or CI (the ``CI`` variable set), unless
``HMMOTION_PROGRESS=1`` forces it (``=0`` turns every bar off). A bar that stops early (EM converged) ends at the
count reached, not at its planned total."""

from __future__ import annotations

import os
import sys


def enabled(requested: bool) -> bool:
    """Whether a bar the caller asked for (``requested``) is shown."""
    force = os.environ.get("HMMOTION_PROGRESS")
    if force is not None and force.strip() in ("0", "1"):
        return requested and force.strip() == "1"
    if not requested or os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        return False
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class _Bar:
    """tqdm with ``close()`` ending at the count reached."""

    def __init__(self, bar):
        self._bar = bar

    def __getattr__(self, name):
        return getattr(self._bar, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        b = self._bar
        if b.total is not None and b.n < b.total:
            b.total = b.n
            b.refresh()
        b.close()


def bar(requested: bool, total: int, desc: str, unit: str = "it"):
    """A progress bar (see the module docstring): tqdm's ``update``/``set_postfix``/``close``."""
    from tqdm.auto import tqdm

    return _Bar(tqdm(total=total, desc=desc, unit=unit, disable=not enabled(requested)))
