"""Train the reader's clause classifier (src/igprm/reading/data/clause_model.npz).

    .venv/bin/python tools/train_clause_model.py [--n 60000] [--seed 2026] [--l2 1e-5]

Build time only (numpy + scipy; the run-time model needs numpy alone). Steps:

1. template split: a share of each label's templates (``--holdout``, chosen by the seed) is
   held out; a corpus is generated from the rest and another from the held-out templates, so
   the held-out accuracy measures paraphrases the model never saw the template of;
2. a multinomial logistic regression (softmax, L2) over the hashed features of
   :func:`igprm.reading.clausemodel.features`, fitted by L-BFGS on the full batch
   (deterministic); held-out accuracy printed, and a temperature fitted on the held-out
   corpus (minimum log loss, golden-section search);
3. the same model refitted on every template's corpus, stored with that temperature: the
   buckets any training clause uses, their weights as int8 with one scale per label;
4. the file is an uncompressed .npz (about 2 MB: loading it takes no decompression);
5. the hand-written dev set (src/igprm/reading/data/clause_dev.json) scored and printed,
   overall and per label: the honest estimate (never used to choose anything here).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
from scipy import optimize, sparse

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from igprm.reading import clausemodel as cm  # noqa: E402
from igprm.reading.training import clause_corpus as cc  # noqa: E402

DEV_PATH = ROOT / "src" / "igprm" / "reading" / "data" / "clause_dev.json"


def matrix(texts: list[str]) -> sparse.csr_matrix:
    """The (n, BUCKETS) feature matrix, rows weighted 1/sqrt(features)."""
    indptr, indices, data = [0], [], []
    for t in texts:
        idx = cm.features(t)
        indices += idx
        data += [1.0 / np.sqrt(len(idx))] * len(idx)
        indptr.append(len(indices))
    return sparse.csr_matrix((np.asarray(data, np.float64), np.asarray(indices, np.int64), np.asarray(indptr)),
                             shape=(len(texts), cm.BUCKETS))


def fit(x: sparse.csr_matrix, y: np.ndarray, n_labels: int, l2: float, iters: int) -> tuple[np.ndarray, np.ndarray]:
    """Softmax regression by L-BFGS: mean log loss + l2/2 |W|^2, over the columns some row
    uses (the others stay 0). Returns (W (BUCKETS, L), b (L,))."""
    cols = np.flatnonzero(np.diff(x.tocsc().indptr))
    x = x[:, cols].tocsr()
    n, d = x.shape
    onehot = np.zeros((n, n_labels))
    onehot[np.arange(n), y] = 1.0
    xt = x.T.tocsr()

    def loss(theta: np.ndarray) -> tuple[float, np.ndarray]:
        w = theta[:d * n_labels].reshape(d, n_labels)
        b = theta[d * n_labels:]
        z = x @ w + b
        z -= z.max(axis=1, keepdims=True)
        ez = np.exp(z)
        s = ez.sum(axis=1, keepdims=True)
        logp = z - np.log(s)
        value = -(onehot * logp).sum() / n + 0.5 * l2 * float((w * w).sum())
        g = (ez / s - onehot) / n
        gw = xt @ g + l2 * w
        gb = g.sum(axis=0)
        return value, np.concatenate([gw.ravel(), gb])

    theta0 = np.zeros(d * n_labels + n_labels)
    res = optimize.minimize(loss, theta0, jac=True, method="L-BFGS-B", options={"maxiter": iters})
    w = np.zeros((cm.BUCKETS, n_labels))
    w[cols] = res.x[:d * n_labels].reshape(d, n_labels)
    return w, res.x[d * n_labels:]


def scores(x: sparse.csr_matrix, w: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.asarray(x @ w + b)


def temperature(z: np.ndarray, y: np.ndarray) -> float:
    """The temperature minimising the log loss of scores ``z`` on labels ``y``."""
    def nll(log_t: float) -> float:
        s = z / np.exp(log_t)
        s = s - s.max(axis=1, keepdims=True)
        return float(-(s[np.arange(len(y)), y] - np.log(np.exp(s).sum(axis=1))).mean())
    res = optimize.minimize_scalar(nll, bounds=(-3.0, 3.0), method="bounded")
    return float(np.exp(res.x))


def ece(p: np.ndarray, y: np.ndarray, bins: int = 10) -> float:
    conf = p.max(axis=1)
    right = p.argmax(axis=1) == y
    out = 0.0
    for lo in np.linspace(0, 1, bins, endpoint=False):
        m = (conf > lo) & (conf <= lo + 1 / bins)
        if m.any():
            out += m.mean() * abs(conf[m].mean() - right[m].mean())
    return float(out)


def softmax(z: np.ndarray) -> np.ndarray:
    z = z - z.max(axis=1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=1, keepdims=True)


def per_label(y: np.ndarray, pred: np.ndarray) -> dict[str, list[int]]:
    out: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    for a, b in zip(y, pred):
        out[cm.LABELS[a]][1] += 1
        out[cm.LABELS[a]][0] += int(a == b)
    return {k: out[k] for k in cm.LABELS if k in out}


def save(path: Path, w: np.ndarray, b: np.ndarray, used: np.ndarray, t: float) -> None:
    rows = np.flatnonzero(used).astype(np.uint32)
    sub = w[rows].astype(np.float32)
    scale = np.maximum(np.abs(sub).max(axis=0), 1e-12) / 127.0
    q = np.clip(np.rint(sub / scale), -127, 127).astype(np.int8)
    np.savez(path, labels=np.asarray(cm.LABELS), buckets=np.int64(cm.BUCKETS), rows=rows, q=q,
                        scale=scale.astype(np.float32), bias=b.astype(np.float32), temperature=np.float64(t))


def cross_validate(args: argparse.Namespace, index: dict[str, int]) -> int:
    """Held-out accuracy over ``args.cv`` folds of the templates (per label, shuffled by the
    seed): each fold's templates are held out once, the model fitted on the rest."""
    rng = np.random.default_rng(args.seed)
    fold: dict[str, int] = {}
    by: dict[str, list[str]] = defaultdict(list)
    for label, i, _, _ in cc.templates():
        by[label].append(cc.template_id(label, i))
    for ids in by.values():
        for k, tid in enumerate(rng.permutation(ids)):
            fold[str(tid)] = k % args.cv
    right, total = Counter(), Counter()
    for k in range(args.cv):
        train = cc.generate(args.n, args.seed + 10 * k, keep=lambda tid: fold[tid] != k)
        test = cc.generate(args.n // 4, args.seed + 10 * k + 1, keep=lambda tid: fold[tid] == k)
        xa, ya = matrix([t for t, _, _ in train]), np.array([index[lab] for _, lab, _ in train])
        xb, yb = matrix([t for t, _, _ in test]), np.array([index[lab] for _, lab, _ in test])
        w, b = fit(xa, ya, len(cm.LABELS), args.l2, args.iters)
        pred = scores(xb, w, b).argmax(axis=1)
        for a, p in zip(yb, pred):
            total[cm.LABELS[a]] += 1
            right[cm.LABELS[a]] += int(a == p)
        print(f"fold {k}: {float((pred == yb).mean()):.4f} on {len(test)}", flush=True)
    out = {"folds": args.cv, "n": args.n, "accuracy": round(sum(right.values()) / sum(total.values()), 4),
           "per_label": {lab: round(right[lab] / total[lab], 3) for lab in cm.LABELS if total[lab]}}
    text = json.dumps(out, indent=1)
    print(text)
    if args.report is not None:
        args.report.write_text(text + "\n", encoding="utf-8")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=60000, help="generated clauses to train on")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--holdout", type=float, default=0.15, help="share of templates held out")
    ap.add_argument("--l2", type=float, default=1e-6)
    ap.add_argument("--iters", type=int, default=300)
    ap.add_argument("--out", type=Path, default=cm.MODEL_PATH)
    ap.add_argument("--cv", type=int, default=0, metavar="K",
                    help="only measure: K folds by template (each template held out once), then exit")
    ap.add_argument("--report", type=Path, default=None, help="also write the printed report (JSON) here")
    args = ap.parse_args(argv)
    assert set(cc.labels()) == set(cm.LABELS), "the corpus and the model name the same labels"
    index = {lab: k for k, lab in enumerate(cm.LABELS)}
    report: dict[str, object] = {"n": args.n, "seed": args.seed, "l2": args.l2}

    t0 = time.time()
    if args.cv:
        return cross_validate(args, index)
    corpora = cc.training_corpora(args.n, args.seed, args.holdout)
    train, test, full = corpora["split"], corpora["held_out"], corpora["full"]
    held = cc.holdout_ids(args.holdout, args.seed)
    xa, ya = matrix([t for t, _, _ in train]), np.array([index[lab] for _, lab, _ in train])
    xb, yb = matrix([t for t, _, _ in test]), np.array([index[lab] for _, lab, _ in test])
    w, b = fit(xa, ya, len(cm.LABELS), args.l2, args.iters)
    zb = scores(xb, w, b)
    acc = float((zb.argmax(axis=1) == yb).mean())
    t = temperature(zb, yb)
    report["held_out_templates"] = {"templates": len(held), "train": len(train), "test": len(test),
                                   "accuracy": round(acc, 4), "temperature": round(t, 4),
                                   "ece_raw": round(ece(softmax(zb), yb), 4),
                                   "ece_calibrated": round(ece(softmax(zb / t), yb), 4),
                                   "per_label": per_label(yb, zb.argmax(axis=1))}
    print(f"held-out templates: {acc:.4f} on {len(test)} clauses ({len(held)} templates); T={t:.3f} "
          f"({time.time() - t0:.0f} s)", flush=True)

    xf, yf = matrix([r[0] for r in full]), np.array([index[r[1]] for r in full])
    w, b = fit(xf, yf, len(cm.LABELS), args.l2, args.iters)
    used = np.asarray((abs(xf) > 0).sum(axis=0)).ravel() > 0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    save(args.out, w, b, used, t)
    report["model"] = {"clauses": len(full), "buckets_used": int(used.sum()),
                       "bytes": args.out.stat().st_size, "train_accuracy":
                       round(float((scores(xf, w, b).argmax(axis=1) == yf).mean()), 4)}

    model = cm.ClauseModel.load(args.out)
    dev = json.loads(DEV_PATH.read_text(encoding="utf-8"))["clauses"]
    yd = np.array([index[d["label"]] for d in dev])
    pd = np.array([index[model.guess(d["text"]).label] for d in dev])
    report["dev"] = {"n": len(dev), "accuracy": round(float((pd == yd).mean()), 4), "per_label": per_label(yd, pd)}
    confusions = Counter((cm.LABELS[a], cm.LABELS[p]) for a, p in zip(yd, pd) if a != p)
    report["dev"]["confusions"] = {f"{a}->{p}": c for (a, p), c in confusions.most_common()}
    text = json.dumps(report, indent=1)
    print(text)
    if args.report is not None:
        args.report.write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
