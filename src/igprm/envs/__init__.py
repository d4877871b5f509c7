"""Evaluation environments: synthetic walls-and-passages maps, indoor real-building crops
and building (floor plans and real buildings under a structured reading).

Each environment is one row of :data:`igprm.envs.registry.ENVIRONMENTS`
(:func:`env_spec`); the names below are views of that table.
"""

from __future__ import annotations

from igprm.envs.registry import ENVIRONMENTS, EnvSpec, env_spec
from igprm.errors import DatasetError

#: The intents of each environment, with exactly these identifiers.
INTENTS: dict[str, tuple[str, ...]] = {name: spec.intents for name, spec in ENVIRONMENTS.items()}

#: The paper's environments: each has sentence corpora, an intent reader and a relevance
#: calibration (code that needs those iterates over these).
ENVS: tuple[str, ...] = tuple(name for name, spec in ENVIRONMENTS.items() if spec.paper)
#: Every environment, the building environment included (datasets, training, evaluation).
ALL_ENVS: tuple[str, ...] = tuple(ENVIRONMENTS)


def check_env(env: str) -> str:
    """Return ``env`` if it names an environment, else raise :class:`DatasetError`."""
    return env_spec(env).name


def check_intent(env: str, intent: str) -> str:
    """Return ``intent`` if it belongs to ``env``, else raise :class:`DatasetError`."""
    check_env(env)
    if intent not in INTENTS[env]:
        raise DatasetError(f"unknown intent {intent!r} for environment {env!r}; "
                           f"expected one of {', '.join(INTENTS[env])}")
    return intent


__all__ = ["ALL_ENVS", "ENVIRONMENTS", "ENVS", "INTENTS", "EnvSpec", "check_env", "check_intent", "env_spec"]
