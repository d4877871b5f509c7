"""Detection metrics of a score threshold: the balanced-accuracy threshold, precision and
recall of "unrelated" and "relevant", and ROC AUC."""

from __future__ import annotations

from typing import Any

import numpy as np

from igprm.errors import ParameterError


def best_threshold(positive: np.ndarray, negative: np.ndarray) -> float:
    """The threshold t maximising balanced accuracy of "score >= t is positive" (mean of
    the positives' recall and the negatives' recall); t is a midpoint between two observed
    scores, the middle one among equally good thresholds."""
    pos, neg = np.sort(np.asarray(positive, float)), np.sort(np.asarray(negative, float))
    if not len(pos) or not len(neg):
        raise ParameterError("a threshold needs positive and negative scores")
    values = np.unique(np.concatenate([pos, neg]))
    mids = (values[:-1] + values[1:]) / 2
    mids = np.where(mids > values[:-1], mids, values[1:])  # neighbours too close to split
    cands = np.concatenate([[values[0] - 1e-6], mids, [values[-1] + 1e-6]])
    tpr = 1.0 - np.searchsorted(pos, cands, side="left") / len(pos)
    tnr = np.searchsorted(neg, cands, side="left") / len(neg)
    bal = (tpr + tnr) / 2
    best = np.flatnonzero(np.isclose(bal, bal.max()))
    return float(cands[best[len(best) // 2]])


def detection_metrics(relevant: np.ndarray, unrelated: np.ndarray, threshold: float) -> dict[str, Any]:
    """Precision and recall of "unrelated" (score < threshold) and of "relevant" for scores
    of relevant and unrelated sentences, with the counts they come from."""
    rel, unr = np.asarray(relevant, float), np.asarray(unrelated, float)
    tp = int((unr < threshold).sum())   # unrelated caught
    fp = int((rel < threshold).sum())   # relevant refused
    fn = len(unr) - tp
    tn = len(rel) - fp
    ratio = lambda a, b: round(a / b, 4) if b else None  # noqa: E731
    return {"unrelated_precision": ratio(tp, tp + fp), "unrelated_recall": ratio(tp, tp + fn),
            "relevant_precision": ratio(tn, tn + fn), "relevant_recall": ratio(tn, tn + fp),
            "counts": {"unrelated_caught": tp, "relevant_refused": fp, "unrelated_passed": fn,
                       "relevant_passed": tn}}


def auc(positive: np.ndarray, negative: np.ndarray) -> float:
    """Area under the ROC curve of separating positive (higher) from negative scores."""
    from scipy.stats import rankdata

    pos, neg = np.asarray(positive, float), np.asarray(negative, float)
    ranks = rankdata(np.concatenate([pos, neg]))
    return float((ranks[:len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


def _rate(flags: np.ndarray) -> float | None:
    return round(float(np.mean(flags)), 4) if len(flags) else None
