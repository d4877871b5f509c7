"""The paper's intents from a structured reading.

``intent_of(reading, env)`` maps a :class:`~igprm.reading.reader.Reading` onto the intents
of ``env`` with :data:`igprm.reading.fields.INTENT_READINGS`, filling fields left null by
fixed rules (:data:`NULL_RULES`):

* synthetic: the passage decides (narrow / wide); with no passage, pace careful reads as
  wide (keep clearance) and anything else as shortest;
* indoor: a robot left null counts as wheeled (the platform that may cross no step, so the
  safe assumption), a pace left null as careful (no step is crossed unless allowed).

Probabilities come from the field confidences: a field with value ``v`` and confidence
``c`` gives ``v`` probability ``c`` and shares ``1 - c`` evenly over its other value and
"not said"; each intent's probability is the product over the fields it needs, after the
null rule folds "not said" into its default value.
"""

from __future__ import annotations

from typing import Mapping

from igprm.errors import DatasetError, InstructionError
from igprm.reading.fields import FIELD_VALUES, INTENT_READINGS
from igprm.reading.reader import Reading

#: The environments with paper intents (the building model reads fields, not intents).
PAPER_ENVS: tuple[str, ...] = tuple(INTENT_READINGS)

#: What a null field counts as, per environment (see the module docstring).
NULL_RULES: dict[str, dict[str, str]] = {
    "synthetic": {"pace": "rapid"},
    "indoor": {"robot": "wheeled", "pace": "careful"},
}


def field_distribution(reading: Reading, field: str) -> dict[str | None, float]:
    """``{value | None: probability}`` of one field from its value and confidence."""
    value = getattr(reading, field)
    conf = float(reading.confidence.get(field, 1.0 if value is None else 0.5))
    choices: list[str | None] = [*FIELD_VALUES[field], None]
    rest = (1.0 - conf) / (len(choices) - 1)
    return {c: (conf if c == value else rest) for c in choices}


def _synthetic(reading: Reading) -> dict[str, float]:
    passage = field_distribution(reading, "passage")
    pace = field_distribution(reading, "pace")
    p_none = passage[None]
    return {"narrow": passage["narrow"],
            "wide": passage["wide"] + p_none * pace["careful"],
            "shortest": p_none * (pace["rapid"] + pace[None])}


def _indoor(reading: Reading) -> dict[str, float]:
    rules = NULL_RULES["indoor"]
    out = {}
    robot = field_distribution(reading, "robot")
    pace = field_distribution(reading, "pace")
    for intent, wanted in INTENT_READINGS["indoor"].items():
        p = 1.0
        for field, dist in (("robot", robot), ("pace", pace)):
            p *= dist[wanted[field]] + (dist[None] if rules[field] == wanted[field] else 0.0)
        out[intent] = p
    return out


def check_paper_env(env: str) -> str:
    """``env`` if it has paper intents, else :class:`DatasetError`."""
    if env not in PAPER_ENVS:
        raise DatasetError(f"environment {env!r} has no paper intents; expected one of {', '.join(PAPER_ENVS)}")
    return env


def intent_of(reading: Reading, env: str) -> tuple[str, dict[str, float]]:
    """(intent, {intent: probability}) of ``reading`` for ``env`` ("synthetic" or "indoor").

    Raises:
        InstructionError: ``reading`` is not a :class:`Reading`.
        DatasetError: ``env`` has no paper intents (not one of :data:`PAPER_ENVS`).
    """
    check_paper_env(env)
    if not isinstance(reading, Reading):
        raise InstructionError(f"intent_of() takes a Reading, got {type(reading).__name__}")
    return _normalised(_INTENT_RULES[env](reading), env)


#: env -> the rule giving each paper intent's unnormalised probability from a reading.
_INTENT_RULES = {"synthetic": _synthetic, "indoor": _indoor}


def _normalised(probs: Mapping[str, float], env: str) -> tuple[str, dict[str, float]]:
    total = sum(probs.values()) or 1.0
    out = {k: round(probs[k] / total, 4) for k in INTENT_READINGS[env]}
    return max(out, key=lambda k: (out[k], -list(out).index(k))), out
