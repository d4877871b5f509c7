"""The drop-in planner under its first name: ``igprm.pipeline`` re-exports
:mod:`igprm.dropin` so scripts written against 0.1 keep working. New code imports
:mod:`igprm.dropin`."""

from __future__ import annotations

import igprm.dropin as _dropin
from igprm.dropin import *  # noqa: F403

__all__ = list(_dropin.__all__)
