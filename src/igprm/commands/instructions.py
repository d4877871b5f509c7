"""``igprm instructions``: diagnose and adapt instruction understanding.

    igprm instructions report --env synthetic [--model NAME|PATH] [--instructions FILE] [--json]
    igprm instructions adapt --env indoor --out DIR [--seed 0] [--steps N]
    igprm instructions calibrate --env synthetic [--model NAME|PATH] [--out FILE] [--seed 0] [--json]

``report`` reads every corpus sentence (and every sentence of FILE, ``{intent: [sentences]}``)
and prints accuracy and confusion per split plus the nearest-seen cosine distribution of the
unseen sentences (a leakage check); ``--json`` prints the whole report as the last line.
``--model`` is a bundled environment name, a reader ``.npz``, a cost-model ``.pt`` or a
registered embedder name (a reader is then fitted on the seen split first).

``adapt`` trains a LoRA adapter on the seen split (supervised contrastive), fits the
reader over the adapted embeddings and writes ``DIR/adapter.npz`` and ``DIR/reader.npz``
(copy them into ``igprm/data/adapters/<env>/`` to bundle them).

``calibrate`` sets the relevance threshold and the ambiguity settings of a reader (default:
the bundled reader of --env) and measures them on held-out data (see
:mod:`igprm.understanding.relevance`); it writes the calibration JSON to FILE (default: the
bundled ``igprm/data/adapters/<env>/relevance.json`` for the bundled reader) and prints the
held-out table.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from igprm.support import print_json_line


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    from igprm.envs import ENVS

    p = subparsers.add_parser("instructions", help="diagnose or adapt instruction understanding")
    sub = p.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True

    r = sub.add_parser("report", help="how every corpus sentence is understood")
    r.add_argument("--env", required=True, choices=ENVS)
    r.add_argument("--model", help="bundled env name, reader .npz, cost-model .pt or embedder name "
                                   "(default: the bundled reader of --env)")
    r.add_argument("--corpus", default="extended", choices=("extended", "paper"),
                   help="corpus whose splits are read (default extended)")
    r.add_argument("--instructions", help="extra JSON file {intent: [sentences]}")
    r.add_argument("--markdown", help="also write the tables to this Markdown file")
    r.add_argument("--json", action="store_true", help="print the report as one JSON line last")
    r.set_defaults(func=run_report)

    a = sub.add_parser("adapt", help="train an adapter and reader on the seen split")
    a.add_argument("--env", required=True, choices=ENVS)
    a.add_argument("--out", required=True, help="folder for adapter.npz and reader.npz")
    a.add_argument("--corpus", default="extended", choices=("extended", "paper"))
    a.add_argument("--base", default="minilm", help="base encoder: minilm (default) or mpnet")
    a.add_argument("--seed", type=int, default=0)
    a.add_argument("--steps", type=int, help="optimiser steps (default: AdapterConfig's)")
    a.add_argument("--rank", type=int, help="LoRA rank")
    a.add_argument("--top-layers", type=int, help="top transformer layers that get LoRA")
    a.add_argument("--json", action="store_true", help="print a JSON summary as the last line")
    a.set_defaults(func=run_adapt)

    c = sub.add_parser("calibrate", help="calibrate the relevance threshold and ambiguity flag")
    c.add_argument("--env", required=True, choices=ENVS)
    c.add_argument("--model", help="reader .npz or cost-model .pt (default: the bundled reader of --env)")
    c.add_argument("--out", help="calibration JSON to write (default: the bundled relevance.json "
                                 "when calibrating the bundled reader)")
    c.add_argument("--seed", type=int, default=0,
                   help="seed of the unrelated/ambiguous halves and the CV folds (default 0)")
    c.add_argument("--json", action="store_true", help="print the calibration as one JSON line last")
    c.set_defaults(func=run_calibrate)


def _report_reader(model: str | None, env: str, corpus: str):  # -> Reader
    from igprm.commands.interpret import load_reader_arg
    from igprm.embed import registered_embedders
    from igprm.errors import ParameterError
    from igprm.understanding.api import load_reader, reader_for
    from igprm.understanding.reader import Reader

    if model is None:
        return load_reader(env)
    path = Path(model)
    is_embedder = not path.suffix and (model in registered_embedders() or ":" in model)
    if is_embedder:
        return reader_for(model, env) if corpus == "extended" else Reader.fit(env, model, corpus=corpus)
    reader = load_reader_arg(model)
    if reader.env != env:
        raise ParameterError(f"--model {model!r} reads {reader.env} instructions, not {env}")
    return reader


def run_report(args: argparse.Namespace) -> int:
    from igprm.envs import INTENTS
    from igprm.instructions import load_instruction_file
    from igprm.understanding.report import build_report

    reader = _report_reader(args.model, args.env, args.corpus)
    extra = load_instruction_file(args.instructions, args.env, INTENTS[args.env]) if args.instructions else None
    report = build_report(reader, corpus=args.corpus, extra=extra,
                          extra_name=Path(args.instructions).name if args.instructions else "file")
    text = report.to_markdown()
    print(text, end="")
    if args.markdown:
        Path(args.markdown).write_text(text)
    if args.json:
        print_json_line(report.to_dict())
    return 0


def run_adapt(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from igprm.instructions import load_corpus
    from igprm.understanding.adapter import AdaptedEmbedder, AdapterConfig, train_adapter
    from igprm.understanding.reader import Reader
    from igprm.understanding.registry import ADAPTER_FILE, READER_FILE

    config = AdapterConfig(seed=args.seed)
    changes = {k: v for k, v in (("steps", args.steps), ("rank", args.rank),
                                 ("top_layers", args.top_layers)) if v is not None}
    config = replace(config, **changes)
    out = Path(args.out)
    start = time.perf_counter()
    adapter = train_adapter(args.env, corpus=args.corpus, base=args.base, config=config)
    train_s = time.perf_counter() - start
    adapter_path = adapter.save(out / ADAPTER_FILE)
    ref = args.env if out.resolve().parts[-3:] == ("data", "adapters", args.env) else str(adapter_path)
    embedder = AdaptedEmbedder(adapter, ref)
    reader = Reader.fit(args.env, embedder, corpus=args.corpus)
    reader.save(out / READER_FILE)
    unseen = load_corpus(args.env, args.corpus).split("unseen")
    got = reader.read([s.text for s in unseen])
    acc = sum(g.intent == s.intent for g, s in zip(got, unseen)) / len(unseen)
    summary = {"env": args.env, "adapter": str(adapter_path), "reader": str(out / READER_FILE),
               "hash": adapter.hash, "embedder": embedder.name, "parameters": adapter.n_parameters(),
               "train_s": round(train_s, 1), "unseen_accuracy": round(acc, 4)}
    print(f"adapter {adapter.hash[:12]} ({adapter.n_parameters()} parameters) trained in "
          f"{train_s:.0f} s; unseen accuracy {acc:.3f}; wrote {adapter_path} and {out / READER_FILE}")
    if args.json:
        print_json_line(summary)
    return 0


def run_calibrate(args: argparse.Namespace) -> int:
    from igprm.commands.interpret import load_reader_arg
    from igprm.errors import ParameterError
    from igprm.understanding.relevance import bundled_calibration_path, calibrate

    if args.out is None and args.model is not None:
        raise ParameterError("give --out FILE when calibrating another reader than the bundled one")
    model = load_reader_arg(args.model) if args.model else args.env
    cal = calibrate(model, seed=args.seed, progress=True)
    if cal.env != args.env:
        raise ParameterError(f"--model {args.model!r} reads {cal.env} instructions, not {args.env}")
    out = cal.save(args.out if args.out else bundled_calibration_path(args.env))
    held, calib = cal.info["heldout"], cal.info["calibration"]
    print(f"{cal.env} reader {cal.embedder}: threshold {cal.threshold:.4f} (balanced accuracy on "
          f"{cal.info['counts']['seen']} seen vs {cal.info['counts']['unrelated_calibration']} unrelated "
          f"calibration sentences); ambiguity: clause >= {cal.clause_confidence:g}, whole <= "
          f"{cal.whole_confidence:g}")
    print("| data | unrelated precision | unrelated recall | relevant precision | relevant recall |")
    print("|---|---|---|---|---|")
    for name, m in (("calibration: seen (leave-one-out) vs unrelated calibration half", calib),
                    ("held out: unseen vs unrelated held-out half", held)):
        print(f"| {name} | {m['unrelated_precision']} | {m['unrelated_recall']} | "
              f"{m['relevant_precision']} | {m['relevant_recall']} |")
    print(f"held-out AUC {held['auc']}; ambiguous recall {held['ambiguous_recall']} (held-out half), "
          f"clear unseen sentences flagged {held['clear_flagged_rate']}")
    print(f"wrote {out}")
    if args.json:
        print_json_line(cal.to_dict())
    return 0
