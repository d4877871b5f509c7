"""Paper intents through the reader, with the embedding reader as a fallback.

The lexicon-and-scope reader decides every field it finds evidence for; a field the
environment's intents need but the sentence leaves null is taken from the bundled
embedding reader (:mod:`igprm.understanding`) of that environment, which reads implicit
goals ("You are greeting guests.", "The meeting starts now.") that no field word names.
The embedding reader is loaded only when a sentence needs it.

Rule (measured best in docs/reading.md):

* synthetic: passage said -> narrow / wide; else pace rapid -> shortest; else (nothing
  said) the embedding reader's intent;
* indoor: robot and pace from the reader where said, each null one from the embedding
  reader's intent (``INTENT_READINGS``).
"""

from __future__ import annotations

from typing import Any, Callable

from igprm.reading.fields import INTENT_READINGS
from igprm.reading.intents import check_paper_env, intent_of
from igprm.reading.reader import Reading

#: Variants of the paper-intent readout compared in docs/reading.md.
VARIANTS: tuple[str, ...] = ("reader", "embedding", "ensemble")


def _embedding(env: str) -> Callable[[str], Any]:
    from igprm.understanding.api import bundled_reader

    reader = bundled_reader(env)
    return lambda text: reader.read([text])[0]


#: env -> whether a reading leaves a field that env's intents need null (synthetic: no
#: passage and no pace; indoor: no robot or no pace).
_UNSAID = {
    "synthetic": lambda r: r.passage is None and r.pace is None,
    "indoor": lambda r: r.robot is None or r.pace is None,
}


def needs_fallback(reading: Reading, env: str) -> bool:
    """Whether ``reading`` leaves a field that ``env``'s intents need null."""
    return _UNSAID[check_paper_env(env)](reading)


def paper_intent(reading: Reading, env: str, fallback: Callable[[str], Any] | None = None
                 ) -> tuple[str, dict[str, float], str]:
    """(intent, probabilities, source) for ``env``; ``source`` is "reading" or "embedding"
    (the fallback decided a field). ``fallback`` maps a text to an object with ``intent``
    and ``probabilities`` (default: the bundled embedding reader of ``env``)."""
    intent, probs = intent_of(reading, env)
    if not needs_fallback(reading, env):
        return intent, probs, "reading"
    other = (fallback or _embedding(env))(reading.text)
    other_probs = {k: round(float(v), 4) for k, v in dict(other.probabilities).items()}
    return _MIXERS[env](reading, env, str(other.intent), other_probs)


def _readout_decides(reading: Reading, env: str, intent: str, probs: dict[str, float]
                     ) -> tuple[str, dict[str, float], str]:
    """synthetic: nothing said, so the embedding readout's intent."""
    return intent, probs, "embedding"


def _fill_unsaid(reading: Reading, env: str, intent: str, probs: dict[str, float]
                 ) -> tuple[str, dict[str, float], str]:
    """indoor: robot and pace from the reading where said, each unsaid one from the readout."""
    said = INTENT_READINGS[env][intent]
    robot = reading.robot or said["robot"]
    pace = reading.pace or said["pace"]
    chosen = next(k for k, v in INTENT_READINGS[env].items() if v == {"robot": robot, "pace": pace})
    mixed = {}
    for k, v in INTENT_READINGS[env].items():  # the embedding's belief over the null fields only
        ok = all(getattr(reading, f) in (None, v[f]) for f in ("robot", "pace"))
        mixed[k] = probs.get(k, 0.0) if ok else 0.0
    total = sum(mixed.values())
    if total <= 0 or max(mixed, key=mixed.get) != chosen:
        mixed = {k: (1.0 if k == chosen else 0.0) for k in mixed}
        total = 1.0
    return chosen, {k: round(v / total, 4) for k, v in mixed.items()}, "embedding"


#: env -> how the embedding readout completes a reading that leaves a needed field unsaid.
_MIXERS = {"synthetic": _readout_decides, "indoor": _fill_unsaid}
