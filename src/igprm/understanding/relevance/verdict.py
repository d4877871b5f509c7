"""The relevance verdict of one instruction: :class:`Relevance`, :func:`assess_relevance`
(relevant, ambiguous or unrelated, with an operator-facing message) and
:func:`check_relevance` (raise unless relevant)."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from igprm.errors import AmbiguousInstructionError, IrrelevantInstructionError
from igprm.instructions.text import check_instruction
from igprm.understanding.relevance.ambiguity import _ambiguity
from igprm.understanding.relevance.data import intent_examples, opposites
from igprm.understanding.relevance.lookup import calibration_for
from igprm.understanding.relevance.space import _space, combine

logger = logging.getLogger(__name__)

VERDICTS: tuple[str, ...] = ("relevant", "ambiguous", "unrelated")
#: Most intents named in a refusal message.
MESSAGE_INTENTS = 3


@dataclass(frozen=True)
class Relevance:
    """How well one instruction fits what a model was trained on.

    Attributes:
        text: the instruction (stripped).
        env: the environment whose reader judged it.
        verdict: "relevant", "ambiguous" or "unrelated".
        score: the relevance score in [-1, 1] (package docstring; higher = closer).
        threshold: the calibrated threshold of this reader (score < threshold: unrelated).
        intent: the understood intent (the reader's most probable one).
        closest_intents: every intent, most probable first.
        message: one operator-facing sentence saying why it was refused, why it is
            ambiguous, or what it was understood as.
    """

    text: str
    env: str
    verdict: str
    score: float
    threshold: float
    intent: str
    closest_intents: list[str]
    message: str

    @property
    def ok(self) -> bool:
        """Whether the verdict is "relevant"."""
        return self.verdict == "relevant"

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON (floats rounded to 4 digits)."""
        return {"text": self.text, "env": self.env, "verdict": self.verdict, "ok": self.ok,
                "score": round(float(self.score), 4), "threshold": round(float(self.threshold), 4),
                "intent": self.intent, "closest_intents": list(self.closest_intents),
                "message": self.message}

    def summary(self) -> dict[str, Any]:
        """The short form plan results carry: verdict, score, threshold, message."""
        d = self.to_dict()
        return {k: d[k] for k in ("verdict", "score", "threshold", "message")}


def _short(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[:limit - 1] + "\u2026"


def _intent_list(env: str, intents: Sequence[str]) -> str:
    examples = intent_examples(env)
    return ", ".join(f'{i} ("{examples[i]}")' if i in examples else i for i in intents)


def assess_relevance(text: str, model: Any = "synthetic") -> Relevance:
    """Judge how well ``text`` fits what ``model`` was trained on.

    Args:
        text: the instruction.
        model: an environment name ("synthetic", "indoor": the bundled reader), a reader
            ``.npz`` or cost-model ``.pt`` path, a :class:`~igprm.understanding.reader.Reader`,
            or a CostModel (its env and embedder, as :meth:`igprm.CostModel.interpret` reads them).

    Raises:
        InstructionError: empty, non-string or over-long text.
        ModelError, ParameterError: an unknown or unusable model.
    """
    checked = check_instruction(text)
    space = _space(model)
    cal = calibration_for(space)
    reader = space.reader
    vecs, base = space.embed([checked])
    score = float(combine(*space.nearest(vecs, base))[0])
    probs = reader.probabilities(vecs)
    order = np.argsort(-probs[0], kind="stable")
    ranked = [reader.intents[int(i)] for i in order]
    intent = ranked[0]
    env = reader.env
    if score < cal.threshold:
        message = (f"does not look like a planning instruction for this model (relevance {score:.2f} < "
                   f"{cal.threshold:.2f}); closest supported intents: "
                   f"{_intent_list(env, ranked[:MESSAGE_INTENTS])}")
        return Relevance(checked, env, "unrelated", score, cal.threshold, intent, ranked, message)
    amb = _ambiguity(space, [checked], probs)
    flagged = (amb.clause[0].min(axis=1) >= cal.clause_confidence) & \
              (amb.whole[0].max(axis=1) <= cal.whole_confidence)
    if flagged.any():
        ax = int(np.flatnonzero(flagged)[0])
        sides = opposites(env)[ax]
        first = [i for i in ranked if i in sides[0]][0]
        second = [i for i in ranked if i in sides[1]][0]
        message = (f'sits between opposite intents: "{_short(amb.which[0, ax, 0])}" reads as {first} and '
                   f'"{_short(amb.which[0, ax, 1])}" as {second}; say which one you want: '
                   f"{_intent_list(env, [first, second])}")
        return Relevance(checked, env, "ambiguous", score, cal.threshold, intent, ranked, message)
    message = (f"understood as {intent} (probability {probs[0, order[0]]:.2f}); relevance {score:.2f} >= "
               f"{cal.threshold:.2f}")
    return Relevance(checked, env, "relevant", score, cal.threshold, intent, ranked, message)


def check_relevance(text: str, model: Any = "synthetic", *, force: bool = False) -> Relevance:
    """:func:`assess_relevance`, raising unless the verdict is "relevant" or ``force`` is set.

    Raises:
        IrrelevantInstructionError: the verdict is "unrelated" (and not ``force``).
        AmbiguousInstructionError: the verdict is "ambiguous" (and not ``force``).
        InstructionError: empty, non-string or over-long text (even with ``force``).
    """
    result = assess_relevance(text, model)
    if result.ok:
        return result
    if force:
        logger.warning("planning anyway (force): %r %s", _short(result.text), result.message)
        return result
    error = IrrelevantInstructionError if result.verdict == "unrelated" else AmbiguousInstructionError
    raise error(f'instruction "{_short(result.text)}" {result.message}; use --force (force=True) to '
                f"plan anyway", relevance=result)
