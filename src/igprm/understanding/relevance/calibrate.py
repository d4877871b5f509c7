"""Making a relevance calibration (``igprm instructions calibrate``): the threshold and the
ambiguity settings fitted on the calibration data, and the held-out measurements stored with
them (the package docstring describes both)."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from igprm.understanding.reader import Reader
from igprm.understanding.relevance.ambiguity import MAX_CLEAR_FLAGGED, _ambiguity, _choose_ambiguity
from igprm.understanding.relevance.calibration import Calibration, reader_hash
from igprm.understanding.relevance.data import (
    _check_seed,
    opposites,
    split_ambiguous,
    split_unrelated,
    texts_hash,
    unrelated_categories,
)
from igprm.understanding.relevance.metrics import _rate, auc, best_threshold, detection_metrics
from igprm.understanding.relevance.space import ADAPTED_WEIGHT, SCORE_RANGE, _space, _Space, combine

#: Seen sentences sharing more than this word-set Jaccard with a seen sentence are not its
#: neighbours when the seen split is scored leave-one-out (the unseen split stays below 0.6).
NEAR_DUPLICATE_JACCARD = 0.6
#: Folds of the cross-validated reader that reads the seen split during calibration.
CV_FOLDS = 5


def _cv_probabilities(reader: Reader, seed: int) -> np.ndarray:
    """Probabilities of the reader's own sentences from a reader refitted on the other folds
    (stratified, seeded), float64 (n, k)."""
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import StratifiedKFold

    y = np.array([reader.intents.index(label) for label in reader.labels])
    folds = min(CV_FOLDS, int(np.bincount(y).min()))
    if folds < 2:
        return reader.probabilities(reader.vectors)
    out = np.zeros((len(y), len(reader.intents)))
    c = float(reader.info.get("C", 1.0))
    for train, test in StratifiedKFold(folds, shuffle=True, random_state=seed).split(reader.vectors, y):
        clf = LogisticRegression(C=c, max_iter=5000).fit(reader.vectors[train], y[train])
        out[np.ix_(test, clf.classes_)] = clf.predict_proba(reader.vectors[test])
    return out


def _near_duplicates(texts: Sequence[str]) -> np.ndarray:
    """bool (n, n): pairs of ``texts`` that are the same sentence or share more than
    :data:`NEAR_DUPLICATE_JACCARD` of their words."""
    from igprm.instructions.corpus import tokens

    sets = [tokens(t) for t in texts]
    n = len(sets)
    out = np.eye(n, dtype=bool)
    for i in range(n):
        si = sets[i]
        for j in range(i + 1, n):
            union = len(si | sets[j])
            if union and len(si & sets[j]) / union > NEAR_DUPLICATE_JACCARD:
                out[i, j] = out[j, i] = True
    return out


def _heldout(space: _Space, corpus: str, seed: int, threshold: float, clause_conf: float,
             whole_conf: float) -> dict[str, Any]:
    """Held-out measurements: "unrelated" detection on the unseen split vs the held-out
    unrelated half (with per-category recall and AUC), the ambiguity flag on the held-out
    ambiguous half and on the unseen split, and the verdict shares of both."""
    from igprm.instructions import load_corpus

    env = space.reader.env
    unseen = [s.text for s in load_corpus(env, corpus).split("unseen")]
    _, u_held = split_unrelated(seed)
    _, a_held = split_ambiguous(env, seed)
    vecs, base = space.embed(unseen + u_held + a_held)
    score = combine(*space.nearest(vecs, base))
    probs = space.reader.probabilities(vecs)
    n_u, n_h = len(unseen), len(u_held)
    s_unseen, s_held, s_amb = score[:n_u], score[n_u:n_u + n_h], score[n_u + n_h:]
    flags_unseen = _ambiguity(space, unseen, probs[:n_u]).flags(clause_conf, whole_conf)
    flags_amb = _ambiguity(space, a_held, probs[n_u + n_h:]).flags(clause_conf, whole_conf)

    def verdicts(scores: np.ndarray, flags: np.ndarray) -> dict[str, float | None]:
        unrelated = scores < threshold
        ambiguous = ~unrelated & flags
        return {"relevant": _rate(~unrelated & ~ambiguous), "ambiguous": _rate(ambiguous),
                "unrelated": _rate(unrelated)}

    caught = dict(zip(u_held, s_held < threshold))
    per_category = {}
    for name, texts in unrelated_categories().items():
        got = [caught[t] for t in texts if t in caught]
        per_category[name] = {"n": len(got), "recall": _rate(np.array(got, dtype=bool))}
    out = detection_metrics(s_unseen, s_held, threshold)
    out.update({
        "auc": round(auc(s_unseen, s_held), 4),
        "per_category_recall": per_category,
        "ambiguous_recall": _rate(flags_amb),
        "clear_flagged_rate": _rate(flags_unseen),
        "ambiguity_counts": {"ambiguous_flagged": int(flags_amb.sum()), "ambiguous": len(a_held),
                             "clear_flagged": int(flags_unseen.sum()), "clear": len(unseen)},
        "unseen_verdicts": verdicts(s_unseen, flags_unseen),
        "ambiguous_verdicts": verdicts(s_amb, flags_amb),
    })
    return out


def calibrate(model: Any = "synthetic", *, seed: int = 0, progress: bool = False) -> Calibration:
    """Calibrate the relevance threshold and the ambiguity settings of ``model``'s reader and
    measure them on held-out data (package docstring). Deterministic for a seed.

    Args:
        model: environment name, reader (file), CostModel (see
            :func:`~igprm.understanding.relevance.assess_relevance`).
        seed: seed of the unrelated and ambiguous halves and of the cross-validation folds.
        progress: show a tqdm bar.
    """
    from tqdm import tqdm

    from igprm.instructions import CORPORA, load_corpus

    seed = _check_seed(seed)
    space = _space(model)
    reader = space.reader
    env = reader.env
    corpus = reader.info.get("corpus") if reader.info.get("corpus") in CORPORA else "extended"
    bar = tqdm(total=5, desc=f"calibrate relevance ({env})", disable=not progress)

    seen = list(reader.texts)
    unseen = [s.text for s in load_corpus(env, corpus).split("unseen")]
    u_cal, u_held = split_unrelated(seed)
    a_cal, a_held = split_ambiguous(env, seed)
    exclude = _near_duplicates(seen)
    seen_nn = space.nearest(reader.vectors, space.base_vectors, exclude=exclude)
    bar.update()

    sets = {"unseen": unseen, "unrelated_calibration": u_cal, "unrelated_heldout": u_held,
            "ambiguous_calibration": a_cal, "ambiguous_heldout": a_held}
    flat = [t for texts in sets.values() for t in texts]
    vecs, base = space.embed(flat)
    nn_all = space.nearest(vecs, base)
    probs_all = reader.probabilities(vecs)
    nn, probs, k = {"seen": seen_nn}, {}, 0
    for name, texts in sets.items():
        nn[name] = (nn_all[0][k:k + len(texts)], nn_all[1][k:k + len(texts)])
        probs[name] = probs_all[k:k + len(texts)]
        k += len(texts)
    bar.update()

    def scores(name: str, weight: float = ADAPTED_WEIGHT) -> np.ndarray:
        return combine(*nn[name], weight=weight)

    threshold = round(best_threshold(scores("seen"), scores("unrelated_calibration")), 6)
    alternatives = {}  # the score's two terms alone, for comparison (docs/instructions.md)
    for label, weight in (("reader_space_only", 1.0), ("base_space_only", 0.0), ("combined", ADAPTED_WEIGHT)):
        t = best_threshold(scores("seen", weight), scores("unrelated_calibration", weight))
        relevant, unrelated = scores("unseen", weight), scores("unrelated_heldout", weight)
        metrics = detection_metrics(relevant, unrelated, t)
        metrics.pop("counts")
        alternatives[label] = {"adapted_weight": weight, "threshold": round(t, 4),
                               "heldout_auc": round(auc(relevant, unrelated), 4), **metrics}
    bar.update()

    seen_amb = _ambiguity(space, seen, _cv_probabilities(reader, seed))
    amb_cal = _ambiguity(space, a_cal, probs["ambiguous_calibration"])
    clause_conf, whole_conf = _choose_ambiguity(amb_cal, seen_amb)
    bar.update()
    heldout = _heldout(space, corpus, seed, threshold, clause_conf, whole_conf)
    calibration = detection_metrics(scores("seen"), scores("unrelated_calibration"), threshold)
    calibration.update({
        "ambiguous_recall": round(float(amb_cal.flags(clause_conf, whole_conf).mean()), 4),
        "seen_flagged_rate": round(float(seen_amb.flags(clause_conf, whole_conf).mean()), 4),
        "max_seen_flagged_rate": MAX_CLEAR_FLAGGED,
    })
    adapter_hash = getattr(getattr(getattr(space.embedder, "inner", space.embedder), "adapter", None),
                           "hash", None)
    info = {
        "adapter_hash": adapter_hash,
        "base_embedder": None if space.base is None else str(space.base.name),
        "corpus": corpus,
        "score": {"definition": "w * nn_reader + (1 - w) * nn_base: highest cosine to the seen "
                                "sentences in the reader's space and in the base encoder's space",
                  "adapted_weight": ADAPTED_WEIGHT, "range": list(SCORE_RANGE),
                  "seen_leave_one_out_jaccard": NEAR_DUPLICATE_JACCARD},
        "ambiguity": {"rule": "two clauses (no negation cue, not only naming the robot) read as opposite "
                              "sides with probability >= clause_confidence while the whole sentence "
                              "gives no side more than whole_confidence",
                      "opposites": [[list(a), list(b)] for a, b in opposites(env)]},
        "hashes": {"seen": texts_hash(seen), **{name: texts_hash(texts) for name, texts in sets.items()}},
        "counts": {"seen": len(seen), **{name: len(texts) for name, texts in sets.items()}},
        "calibration": calibration,
        "heldout": heldout,
        "alternatives": alternatives,
    }
    bar.update()
    bar.close()
    return Calibration(env, reader.embedder_name, reader_hash(reader), threshold,
                       clause_conf, whole_conf, seed, info)
