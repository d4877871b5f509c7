"""Error types raised for bad input.

Every error the library raises on purpose derives from :class:`IgprmError`, so callers
can catch the library's errors and nothing else. Each subclass also derives from
``ValueError`` because every one of them describes an invalid argument or file.
"""

from __future__ import annotations


class IgprmError(ValueError):
    """Base of every error raised by igprm for bad input."""


class MapError(IgprmError):
    """A map file or occupancy array cannot be read or is malformed."""


class CostMapError(IgprmError):
    """A cost map has the wrong shape, non-finite values or values outside [0, 1]."""


class PointError(IgprmError):
    """A start or goal point lies outside the map or inside an obstacle."""


class ParameterError(IgprmError):
    """A planner, model or command parameter is out of range or unknown."""


class InstructionError(IgprmError):
    """An instruction is empty, not a string, or otherwise unusable."""


class ModelError(IgprmError):
    """A model checkpoint, backbone or embedder is missing, corrupt or mismatched."""


class DatasetError(IgprmError):
    """An environment, corpus or dataset is unknown or malformed."""


class RegionError(IgprmError):
    """A regions file (named places) is malformed, a region is degenerate or off the map,
    names clash, or a place name is unknown."""


class RouteGraphError(IgprmError):
    """A route graph file (Nav2 Route Server GeoJSON) is malformed: no nodes or edges, a
    missing, duplicate or out-of-range id, an edge naming a missing node, a bad cost."""


class RefusedInstructionError(InstructionError):
    """The gate refuses a readable sentence (:mod:`igprm.costs.gating`): it is not about the
    route, part of it is not understood, or it asks for opposite things. ``--force`` /
    ``force=True`` plans anyway with a note."""


class NotUnderstoodError(RefusedInstructionError):
    """A clause of the sentence that is about the route was not understood, or the sentence
    says nothing about the route at all. The message names the clause; ``clauses`` holds
    the clauses not understood."""

    def __init__(self, message: str, clauses: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.clauses = tuple(clauses)


class IrrelevantInstructionError(RefusedInstructionError):
    """An instruction does not look like anything the model was trained on (its relevance
    score is below the calibrated threshold; see :mod:`igprm.understanding.relevance`).
    ``relevance`` holds the :class:`~igprm.understanding.relevance.Relevance` verdict."""

    def __init__(self, message: str, relevance: object = None) -> None:
        super().__init__(message)
        self.relevance = relevance


class AmbiguousInstructionError(RefusedInstructionError):
    """An instruction asks for opposite intents at once ("take the wide and the narrow
    passages"). ``relevance`` holds the :class:`~igprm.understanding.relevance.Relevance`."""

    def __init__(self, message: str, relevance: object = None) -> None:
        super().__init__(message)
        self.relevance = relevance
