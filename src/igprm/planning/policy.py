"""Planning policies: ``"igprm"`` (edges weigh the cost integral, :mod:`igprm.planning.edgecost`)
and ``"prm"`` (edges weigh their length), and the cost map each one needs. Shared by the
roadmap and the grid search, below both."""

from __future__ import annotations

from typing import Any

import numpy as np

from igprm.costmap import check_cost_map
from igprm.errors import CostMapError, ParameterError

POLICIES: tuple[str, ...] = ("igprm", "prm")


def check_policy(policy: Any) -> str:
    """Return ``policy`` if it is "igprm" or "prm", else raise :class:`ParameterError`."""
    if policy not in POLICIES:
        raise ParameterError(f"unknown policy {policy!r}; expected one of {', '.join(POLICIES)}")
    return str(policy)


def policy_cost_map(policy: str, cost: Any, shape: tuple[int, int]) -> np.ndarray | None:
    """The validated cost map a planning policy uses: required for "igprm" (else
    :class:`CostMapError`), checked but dropped for "prm" (a length-only planner)."""
    if policy == "igprm":
        if cost is None:
            raise CostMapError("policy 'igprm' needs a cost map (float (H, W) in [0, 1]); "
                               "pass cost=... or use policy='prm'")
        return check_cost_map(cost, shape)
    if cost is not None:
        check_cost_map(cost, shape)
    return None
