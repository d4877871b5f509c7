"""Evaluation environments: synthetic walls-and-passages maps, indoor real-building crops
and building (floor plans and real buildings under a structured reading)."""

from __future__ import annotations

from igprm.errors import DatasetError
from igprm.reading.fields import all_reading_keys

#: The intents of each environment, with exactly these identifiers.
INTENTS: dict[str, tuple[str, ...]] = {
    "synthetic": ("narrow", "wide", "shortest"),
    "indoor": ("wheeled_careful", "wheeled_rapid", "legged_careful", "legged_rapid"),
    # the building environment's "intents" are the 27 reading keys ("wide+careful", "none", ...)
    "building": all_reading_keys(),
}

#: The paper's environments: each has sentence corpora, an intent reader and a relevance
#: calibration (code that needs those iterates over these).
ENVS: tuple[str, ...] = ("synthetic", "indoor")
#: Every environment, the building environment included (datasets, training, evaluation).
ALL_ENVS: tuple[str, ...] = tuple(INTENTS)


def check_env(env: str) -> str:
    """Return ``env`` if it names an environment, else raise :class:`DatasetError`."""
    if env not in INTENTS:
        raise DatasetError(f"unknown environment {env!r}; expected one of {', '.join(ALL_ENVS)}")
    return env


def check_intent(env: str, intent: str) -> str:
    """Return ``intent`` if it belongs to ``env``, else raise :class:`DatasetError`."""
    check_env(env)
    if intent not in INTENTS[env]:
        raise DatasetError(f"unknown intent {intent!r} for environment {env!r}; "
                           f"expected one of {', '.join(INTENTS[env])}")
    return intent
