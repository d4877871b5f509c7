"""``igprm evaluate``: the paper's evaluation sweep, its figures and the embedding ablation.

::

    igprm evaluate --env synthetic|indoor [--data DIR] [--split test] [--nodes 50,150,300]
                   [--methods igprm,prm,oracle,astar] [--model NAME|PATH] [--instructions FILE]
                   [--seeds K] [--jobs J] [--scheduler ADDRESS] --out DIR
    igprm evaluate figures SUMMARY.json [...] --out PNG
    igprm evaluate qualitative --env ENV [--data DIR] [--model NAME|PATH] --out PNG
    igprm evaluate ablation [--data DIR] --out DIR
"""

from __future__ import annotations

import argparse
import sys

from igprm.support import parse_int_list
from igprm.envs import ALL_ENVS
from igprm.support import positive_int


_positive = positive_int


def _jobs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value == 0 or value < -1:
        raise argparse.ArgumentTypeError(f"expected a positive integer or -1 (all cores), got {text!r}")
    return value


def _names(text: str) -> list[str]:
    values = [v.strip() for v in text.split(",") if v.strip()]
    if not values:
        raise argparse.ArgumentTypeError("expected comma-separated names")
    return values


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "evaluate", help="evaluate methods on a test split (SPL, DTW vs nodes), figures, ablation",
        description="Run every method on every test instance at each node count with K roadmap seeds; "
                    "write OUT/rows.csv, OUT/summary.json and OUT/nodes.png. A re-run skips finished "
                    "queries (OUT/rows.jsonl).")
    p.add_argument("--env", choices=ALL_ENVS, help="environment (required for the sweep)")
    p.add_argument("--data", metavar="DIR", help="dataset folder (default: built from seed 0 and cached)")
    p.add_argument("--corpus", default="extended", choices=("extended", "paper"),
                   help="corpus of the default dataset when --data is not given (extended)")
    p.add_argument("--split", default="test", choices=("train", "val", "test"), help="split to evaluate (test)")
    p.add_argument("--nodes", type=parse_int_list, default=[50, 150, 300], help="node counts (50,150,300)")
    p.add_argument("--methods", type=_names, default=["igprm", "prm", "oracle", "astar"],
                   help="comma-separated methods: igprm, prm, oracle, astar (all)")
    p.add_argument("--model", metavar="NAME|PATH", help="bundled model name or checkpoint (default: the env's)")
    p.add_argument("--conditioning", choices=("sentence", "reading"), default=None,
                   help="what the model is conditioned on: for the paper's models the sentence's embedding "
                        "(default: the paper's protocol, for its tables) or the prototype of the intent the "
                        "structured reading gives (reading: the planner's default, igprm.costs.conditioning); "
                        "the building model is conditioned on the reading only")
    p.add_argument("--instructions", metavar="FILE",
                   help="JSON {intent: [sentences]}: each instance gets a sentence of its intent (set 'custom')")
    p.add_argument("--seeds", type=_positive, default=3, help="roadmap seeds per instance (3)")
    p.add_argument("--seed", type=int, default=0, help="base seed of roadmaps and --instructions draws (0)")
    p.add_argument("--limit", type=_positive, default=None, help="evaluate only the first N instances")
    p.add_argument("--jobs", type=_jobs, default=1, help="parallel worker processes, -1 = all cores (1)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run the planning on a Dask scheduler (tcp://host:port)")
    p.add_argument("--ci", default="bootstrap", choices=("bootstrap", "normal"), help="95%% interval method")
    p.add_argument("--threads", type=_positive, default=None, help="torch CPU threads for cost prediction")
    p.add_argument("--no-figure", action="store_true", help="do not write OUT/nodes.png")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--out", metavar="DIR", help="output folder (required for the sweep)")
    p.set_defaults(func=run, action=None)

    sub = p.add_subparsers(dest="action", metavar="ACTION")
    f = sub.add_parser("figures", help="SPL/DTW vs nodes figure of a summary.json")
    f.add_argument("summary", help="summary.json or its evaluation folder")
    f.add_argument("--methods", type=_names, default=["igprm", "prm", "oracle"], help="methods (igprm,prm,oracle)")
    f.add_argument("--sets", type=_names, default=["seen", "unseen"], help="instruction sets (seen,unseen)")
    f.add_argument("--out", required=True, metavar="PNG")
    f.set_defaults(func=run_figures)

    q = sub.add_parser("qualitative", help="IG-PRM vs PRM panels on a few test instances")
    q.add_argument("--env", required=True, choices=ALL_ENVS)
    q.add_argument("--data", metavar="DIR", help="dataset folder (default: built from seed 0 and cached)")
    q.add_argument("--model", metavar="NAME|PATH", help="bundled model name or checkpoint (default: the env's)")
    q.add_argument("--indices", type=parse_int_list, default=None,
                   help="test instance indices (default: the first of each intent)")
    q.add_argument("--nodes", type=_positive, default=150, help="roadmap nodes (150)")
    q.add_argument("--seed", type=int, default=0, help="roadmap seed (0)")
    q.add_argument("--out", required=True, metavar="PNG")
    q.set_defaults(func=run_qualitative)

    a = sub.add_parser("ablation", help="embedding-dimension ablation on synthetic (trains 7 models; resumable)",
                       description="Train the default backbone at d in --dims and at 384 without projection "
                                   "on synthetic data, evaluate IG-PRM on the test split; re-run to resume.")
    a.add_argument("--data", metavar="DIR", help="synthetic dataset (default: built with --corpus, seed 0)")
    a.add_argument("--corpus", default="paper", choices=("extended", "paper"), help="default dataset corpus (paper)")
    a.add_argument("--dims", type=parse_int_list, default=[8, 16, 32, 64, 128, 256], help="projected dimensions")
    a.add_argument("--no-identity", action="store_true", help="skip the 384-D variant without projection")
    a.add_argument("--backbone", default=None, help="backbone (default: the default backbone)")
    a.add_argument("--epochs", type=_positive, default=30)
    a.add_argument("--batch-size", type=_positive, default=64)
    a.add_argument("--seed", type=int, default=0)
    a.add_argument("--device", default="auto", help="auto, cpu or cuda")
    a.add_argument("--bf16", action="store_true", help="bfloat16 autocast while training")
    a.add_argument("--nodes", type=_positive, default=300, help="IG-PRM nodes of the evaluation (300)")
    a.add_argument("--seeds", type=_positive, default=3)
    a.add_argument("--limit", type=_positive, default=None, help="evaluate only the first N test instances")
    a.add_argument("--jobs", type=_jobs, default=1)
    a.add_argument("--threads", type=_positive, default=None, help="torch CPU threads")
    a.add_argument("--no-progress", action="store_true")
    a.add_argument("--out", required=True, metavar="DIR")
    a.set_defaults(func=run_ablation)


def _data_dir(args: argparse.Namespace, env: str) -> str:
    from igprm.experiments.inputs import default_dataset

    if args.data:
        return args.data
    return str(default_dataset(env, corpus=getattr(args, "corpus", "extended"),
                               progress=not getattr(args, "no_progress", False)))


def _set_threads(threads: int | None) -> None:
    if threads:
        import torch

        torch.set_num_threads(threads)


def _fmt(value: object) -> str:
    return "-" if value is None else f"{value:.3f}" if isinstance(value, float) else str(value)


def print_table(summary: dict) -> None:
    """One line per method, nodes and instruction set."""
    print(f"{'method':8} {'nodes':>5} {'set':16} {'n':>4} {'success':>8} {'spl':>7} {'dtw':>9} {'ndtw':>7}")
    for method, by_nodes in summary["results"].items():
        for nodes, by_set in by_nodes.items():
            for name, e in by_set.items():
                print(f"{method:8} {nodes:>5} {name:16} {e['n']:>4} {_fmt(e['success']):>8} {_fmt(e['spl']):>7} "
                      f"{_fmt(e['dtw']):>9} {_fmt(e['ndtw']):>7}")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from igprm.errors import ParameterError
    from igprm.experiments.evaluate import evaluate

    if not args.env or not args.out:
        raise ParameterError("the sweep needs --env and --out (or name an action: figures, qualitative, ablation)")
    _set_threads(args.threads)
    data = _data_dir(args, args.env)
    summary = evaluate(data, args.out, split=args.split, env=args.env, model=args.model,
                       conditioning=args.conditioning, methods=args.methods,
                       nodes=args.nodes, seeds=args.seeds,
                       instructions=args.instructions, jobs=args.jobs, scheduler=args.scheduler, seed=args.seed,
                       limit=args.limit, ci_method=args.ci, progress=not args.no_progress,
                       command="igprm " + " ".join(sys.argv[1:]))
    if not args.no_figure and any(m != "astar" for m in summary["methods"]):
        from igprm.experiments.figures import nodes_figure

        sets = ("custom",) if args.instructions else ("seen", "unseen")
        nodes_figure(summary, Path(args.out) / "nodes.png", sets=sets,
                     methods=[m for m in ("igprm", "prm", "oracle") if m in summary["methods"]])
    print_table(summary)
    print(f"wrote {Path(args.out) / 'rows.csv'} and {Path(args.out) / 'summary.json'}")
    return 0


def run_figures(args: argparse.Namespace) -> int:
    from igprm.experiments.evaluate import load_summary
    from igprm.experiments.figures import nodes_figure

    path = nodes_figure(load_summary(args.summary), args.out, methods=args.methods, sets=args.sets)
    print(f"wrote {path}")
    return 0


def run_qualitative(args: argparse.Namespace) -> int:
    from igprm.dataset import load_dataset
    from igprm.experiments.inputs import load_model
    from igprm.experiments.figures import qualitative_figure

    ds = load_dataset(_data_dir(args, args.env), "test")
    model, _ = load_model(args.model, ds.env)
    path = qualitative_figure(ds, model, args.out, indices=args.indices, nodes=args.nodes, seed=args.seed)
    print(f"wrote {path}")
    return 0


def run_ablation(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from igprm.experiments.ablation import run_ablation as ablate
    from igprm.experiments.figures import ablation_figure

    _set_threads(args.threads)
    doc = ablate(args.out, data=args.data, corpus=args.corpus, dims=args.dims, identity=not args.no_identity,
                 backbone=args.backbone, epochs=args.epochs, batch_size=args.batch_size, seed=args.seed,
                 nodes=args.nodes, seeds=args.seeds, jobs=args.jobs, device=args.device, bf16=args.bf16,
                 limit=args.limit, progress=not args.no_progress)
    if any(v.get("results") for v in doc["variants"]):
        ablation_figure(doc, Path(args.out) / "ablation.png")
    for v in doc["variants"]:
        res = v.get("results") or {}
        line = {"variant": v["folder"], "status": v["status"],
                **{f"{s}_{m}": (res.get(s) or {}).get(m) for s in ("seen", "unseen") for m in ("spl", "dtw")}}
        print(json.dumps(line))
    return 0
