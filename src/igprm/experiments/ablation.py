"""The embedding-dimension ablation (paper Fig. "Ablation Study"): the default backbone
trained with the instruction embedding projected to d in {8, 16, 32, 64, 128, 256} and with
the raw 384-D embedding (no projection), each evaluated with IG-PRM at one node count on
the test split, seen and unseen instructions.

Resumable: each variant trains in ``out/<variant>/`` through :func:`igprm.model.train`
(which resumes from its ``last.pt`` and does nothing once finished) and evaluates into
``out/<variant>/eval/`` (whose row cache skips finished queries); ``out/ablation.json`` is
rewritten after every variant. Stop it at any time and run the same call again.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from igprm.errors import ParameterError

logger = logging.getLogger(__name__)

#: Projected dimensions of the paper's ablation.
DIMS: tuple[int, ...] = (8, 16, 32, 64, 128, 256)
#: The environment the ablation runs on (the paper's).
ABLATION_ENV = "synthetic"
ABLATION_FILE = "ablation.json"
FORMAT = "igprm-ablation"


@dataclass(frozen=True)
class Variant:
    """One ablation run: ``embed_dim`` d and whether the projection is the identity."""

    embed_dim: int
    identity: bool = False

    @property
    def folder(self) -> str:
        return f"d{self.embed_dim}-identity" if self.identity else f"d{self.embed_dim}"

    @property
    def label(self) -> str:
        return f"{self.embed_dim}\n(no proj.)" if self.identity else str(self.embed_dim)


def variants(dims: Sequence[int] = DIMS, identity: bool = True, raw_dim: int = 384) -> list[Variant]:
    """The variants: each of ``dims`` projected, then ``raw_dim`` without projection."""
    out = []
    for d in dims:
        if isinstance(d, bool) or not isinstance(d, int) or d < 1:
            raise ParameterError(f"embedding dimensions must be positive integers, got {d!r}")
        out.append(Variant(int(d)))
    if identity:
        out.append(Variant(int(raw_dim), identity=True))
    if not out:
        raise ParameterError("the ablation has no variant to run")
    return out


def run_ablation(out: str | Path, *, data: str | Path | None = None, corpus: str = "paper",
                 dims: Sequence[int] = DIMS, identity: bool = True, backbone: str | None = None,
                 backbone_kwargs: Mapping[str, Any] | None = None, epochs: int = 30, batch_size: int = 64,
                 seed: int = 0, nodes: int = 300, seeds: int = 3, jobs: int = 1, device: str = "auto",
                 bf16: bool = False, embedder: Any = "minilm", limit: int | None = None,
                 progress: bool = True) -> dict[str, Any]:
    """Train and evaluate every variant; return (and write) the ablation document.

    Args:
        out: output folder (one sub-folder per variant, plus ablation.json).
        data: synthetic dataset folder (default: the default dataset built with ``corpus``).
        corpus: corpus of the default dataset ("paper", as in the paper's ablation).
        dims, identity: the variants (:func:`variants`; the unprojected one has the
            embedder's dimension, 384 for MiniLM).
        backbone, backbone_kwargs, epochs, batch_size, seed, device, bf16: passed to
            :func:`igprm.model.train` (backbone None = the default backbone).
        nodes, seeds, jobs, limit: of the IG-PRM evaluation of each variant.
        embedder: sentence embedder (a registered name or an object with name, dim, embed).
    """
    from igprm.dataset import load_dataset
    from igprm.experiments.evaluate import evaluate
    from igprm.dataset import data_hash
    from igprm.experiments.inputs import default_dataset
    from igprm.model.backbones import DEFAULT_BACKBONE
    from igprm.model.costmodel import CostModel
    from igprm.model.train import train

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    data_dir = Path(data) if data is not None else default_dataset(ABLATION_ENV, corpus=corpus, progress=progress)
    tr, va, te = (load_dataset(data_dir, s) for s in ("train", "val", "test"))
    if tr.env != ABLATION_ENV:
        raise ParameterError(f"the ablation runs on {ABLATION_ENV} data; {data_dir} holds {tr.env!r}")
    backbone = backbone or DEFAULT_BACKBONE
    doc: dict[str, Any] = {
        "format": FORMAT, "env": tr.env, "data": {"path": str(data_dir.resolve()), "data_hash": data_hash(tr.manifest),
                                                  "corpus": tr.manifest.get("corpus")},
        "backbone": backbone, "backbone_kwargs": dict(backbone_kwargs or {}), "epochs": epochs,
        "batch_size": batch_size, "seed": seed, "nodes": nodes, "seeds": seeds, "variants": [],
    }
    if isinstance(embedder, str):
        from igprm.embed import get_embedder

        raw_dim = int(get_embedder(embedder).dim)
    else:
        raw_dim = int(embedder.dim)
    for var in variants(dims, identity, raw_dim):
        entry: dict[str, Any] = {"label": var.label, "folder": var.folder, "embed_dim": var.embed_dim,
                                 "projection": "identity" if var.identity else "gaussian", "status": "pending"}
        doc["variants"].append(entry)
        kwargs: dict[str, Any] = {}
        if var.identity:
            kwargs["projection"] = "identity"
        vdir = folder / var.folder
        result = train(tr, va, out_dir=vdir, backbone=backbone, backbone_kwargs=backbone_kwargs,
                       embed_dim=var.embed_dim, epochs=epochs, batch_size=batch_size, seed=seed, embedder=embedder,
                       device=device, bf16=bf16, progress=progress, **kwargs)
        entry["train"] = {"best_epoch": result.best_epoch, "best_val_loss": result.best_val_loss,
                          "epochs": result.epochs, "seconds": result.seconds}
        model = CostModel.load(result.best_path, embedder=None if isinstance(embedder, str) else embedder)
        summary = evaluate(te, vdir / "eval", model=model, methods=("igprm",), nodes=(nodes,), seeds=seeds,
                           jobs=jobs, seed=seed, limit=limit, progress=progress,
                           command=f"igprm evaluate ablation (variant {var.folder})")
        entry["results"] = summary["results"]["igprm"][str(nodes)]
        entry["model_fingerprint"] = summary["model"]["fingerprint"]
        entry["status"] = "done"
        _write(folder, doc)
    _write(folder, doc)
    return doc


def _write(folder: Path, doc: Mapping[str, Any]) -> None:
    (folder / ABLATION_FILE).write_text(json.dumps(doc, indent=2, allow_nan=False) + "\n", encoding="utf-8")


def load_ablation(path: str | Path) -> dict[str, Any]:
    """Read an ablation.json (the file or its folder); :class:`DatasetError` if it is not one."""
    from igprm.experiments.documents import read_document

    return read_document(path, ABLATION_FILE, FORMAT, "ablation document")
