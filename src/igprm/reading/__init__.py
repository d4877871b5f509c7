"""Structured reading of an instruction: passage, pace, robot and named places.

    >>> from igprm.reading import read
    >>> r = read("wheeled robot, carefully, and keep to the wide corridors")
    >>> r.passage, r.pace, r.robot
    ('wide', 'careful', 'wheeled')

:func:`read` is the lexicon-and-scope reader (deterministic, no model, a few ms);
:func:`intent_of` maps a reading onto the paper's intents of an environment
(:func:`igprm.understanding.ensemble.paper_intent` adds the embedding reader, a layer
above, as a fallback for fields the sentence leaves unsaid). See docs/reading.md.

Only :mod:`igprm.reading.fields` is imported with the package (``igprm.envs`` imports it);
the reader loads on first use of its names.
"""

from __future__ import annotations

from igprm.lazy import lazy_getattr
from igprm.reading.fields import (
    CAREFUL_ZONE_SPEED,
    CODE_DIM,
    CONSTRAINT_FIELDS,
    FIELD_VALUES,
    FIELDS,
    INTENT_READINGS,
    PLACE_FIELDS,
    all_reading_keys,
    parse_reading_key,
    reading_code,
    reading_key,
    Zone,
)

_LAZY = {
    "Reading": "igprm.reading.reader", "read": "igprm.reading.reader",
    "read_many": "igprm.reading.reader", "intent_of": "igprm.reading.intents",
    "NULL_RULES": "igprm.reading.intents", "PAPER_ENVS": "igprm.reading.intents",
}
__getattr__ = lazy_getattr(__name__, _LAZY, globals())

__all__ = [
    "CODE_DIM", "FIELDS", "FIELD_VALUES", "INTENT_READINGS", "NULL_RULES", "PAPER_ENVS",
    "PLACE_FIELDS", "Reading", "Zone", "CONSTRAINT_FIELDS", "CAREFUL_ZONE_SPEED", "all_reading_keys", "intent_of",
    "parse_reading_key", "read", "read_many", "reading_code", "reading_key",
]
