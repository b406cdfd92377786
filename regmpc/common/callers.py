"""Where a warning should point: at the user's line, not at the package's inside."""

from __future__ import annotations

import os
import sys

_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep


def user_stacklevel() -> int:
    """The ``stacklevel`` for a ``warnings.warn`` made by the caller of this function that names the
    first frame outside the regmpc package (the user's call, however deep inside the package the
    warning is raised; a fixed stacklevel points inside it for some routes, and Python shows a
    DeprecationWarning only when it points at ``__main__``)."""
    frame = sys._getframe(1)
    level = 1
    while frame.f_back is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE):
        frame = frame.f_back
        level += 1
    return level
