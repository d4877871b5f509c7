"""Instruction relevance: refuse sentences the model does not understand, flag ambiguous ones.

The paper's cost network "hallucinates" a cost map for any sentence, related or not. Before a
sentence reaches it, :func:`assess_relevance` gives one of three verdicts:

* ``"unrelated"``: the relevance score is below the environment's calibrated threshold;
* ``"ambiguous"``: relevant, but two clauses of the sentence ask for opposite intents
  (``"take the wide and the narrow passages"``);
* ``"relevant"``: neither.

**Score** (range [-1, 1], higher = closer to what the model was trained on):
``w * nn_reader + (1 - w) * nn_base`` with ``w =`` :data:`ADAPTED_WEIGHT`, where ``nn_reader``
is the highest cosine similarity of the sentence to the seen-split sentences of the reader in
the reader's embedding space (the adapted encoder the reader reads) and ``nn_base`` the same
in the space of that encoder without its adapter. When the reader reads a plain encoder both
terms are the same number. The adapted space alone is a poor judge: supervised contrastive
training pulls every sentence onto some intent cluster (docs/instructions.md measures it).

**Ambiguity**: the sentence is cut into clauses at punctuation and at but/and/or/yet/while/
though/although/whereas/however/then; clauses with a negation cue are dropped (a negated
fragment read alone flips its meaning), and so are pieces that only name the robot (a robot
word of ``igprm.instructions.corpus.ROBOT_WORDS`` or robot/bot, with fewer than two other
words: "robot dog", "okay hexapod"), which a reader reads as the robot's usual manner; a
one-word piece ("slowly") is a clause. It is ambiguous when one clause gives one
side of an opposite pair (``instructions/data/ambiguous.json``) a probability of at least
``clause_confidence`` and another clause the other side, while the whole sentence gives
neither side more than ``whole_confidence``.

**Calibration** (:func:`calibrate`, ``igprm instructions calibrate``): the threshold maximises
balanced accuracy between the seen split (scored leave-one-out, ignoring seen sentences that
share more than :data:`NEAR_DUPLICATE_JACCARD` of their words, as the unseen split was written
to) and the calibration half of the unrelated sentences; the ambiguity settings give the highest
recall on the calibration half of the ambiguous sentences among those that flag at most
:data:`MAX_CLEAR_FLAGGED` of the seen sentences (read by a cross-validated reader). The unseen
split and the held-out halves are only measured. Bundled calibrations live in
``igprm/data/adapters/<env>/relevance.json`` and are tied to the reader (embedder name with
adapter hash, and :func:`reader_hash`); a reader without a matching calibration is calibrated
once (seed 0) and the result cached on disk.

Modules, from the bottom up: ``data`` (opposites, ambiguous and unrelated sentences, their
seeded halves), ``metrics`` (threshold, precision/recall, AUC), ``cache`` (the disk cache),
``space`` (the score), ``ambiguity`` (clauses and the ambiguity rule), ``calibration`` (the
record and its file), ``calibrate`` (making one), ``lookup`` (which one a reader uses) and
``verdict`` (:func:`assess_relevance`, :func:`check_relevance`). Every public name is
importable from this package.
"""

from __future__ import annotations

from igprm.understanding.relevance.ambiguity import (
    CLAUSE_CONFIDENCES,
    MAX_CLEAR_FLAGGED,
    WHOLE_CONFIDENCES,
    clauses,
)
from igprm.understanding.relevance.calibrate import CV_FOLDS, NEAR_DUPLICATE_JACCARD, calibrate
from igprm.understanding.relevance.calibration import (
    CALIBRATION_FILE,
    CALIBRATION_FORMAT,
    Calibration,
    bundled_calibration_path,
    load_calibration,
    reader_hash,
)
from igprm.understanding.relevance.data import (
    ambiguous_sentences,
    are_opposite,
    intent_examples,
    opposites,
    split_ambiguous,
    split_unrelated,
    stratified_halves,
    texts_hash,
    unrelated_categories,
)
from igprm.understanding.relevance.lookup import calibration_for, measure
from igprm.understanding.relevance.metrics import auc, best_threshold, detection_metrics
from igprm.understanding.relevance.space import ADAPTED_WEIGHT, SCORE_RANGE, combine
from igprm.understanding.relevance.verdict import (
    MESSAGE_INTENTS,
    VERDICTS,
    Relevance,
    assess_relevance,
    check_relevance,
)

__all__ = [
    "ADAPTED_WEIGHT", "CALIBRATION_FILE", "CALIBRATION_FORMAT", "CLAUSE_CONFIDENCES", "CV_FOLDS",
    "Calibration", "MAX_CLEAR_FLAGGED", "MESSAGE_INTENTS", "NEAR_DUPLICATE_JACCARD", "Relevance",
    "SCORE_RANGE", "VERDICTS", "WHOLE_CONFIDENCES", "ambiguous_sentences", "are_opposite",
    "assess_relevance", "auc", "best_threshold", "bundled_calibration_path", "calibrate",
    "calibration_for", "check_relevance", "clauses", "combine", "detection_metrics",
    "intent_examples", "load_calibration", "measure", "opposites", "reader_hash", "split_ambiguous",
    "split_unrelated", "stratified_halves", "texts_hash", "unrelated_categories",
]
