"""The drop-in planner under its first name: ``igprm.pipeline`` re-exports
:mod:`igprm.dropin` so scripts written against 0.1 keep working. New code imports
:mod:`igprm.dropin`."""

from __future__ import annotations

from igprm.dropin import *  # noqa: F401,F403
from igprm.dropin import __all__  # noqa: F401
