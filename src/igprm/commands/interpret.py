"""``igprm interpret``: what each instruction is understood as, before the robot moves.

    igprm interpret --model synthetic "squeeze through the small gaps"
    igprm interpret --model indoor --file sentences.txt --json

``--file`` holds one sentence a line, or the JSON object ``{intent: [sentences]}`` that
``igprm evaluate --instructions`` takes (then the accuracy is reported too). Each line also
gives the relevance verdict (relevant, ambiguous or unrelated: see
:mod:`igprm.understanding.relevance`). With ``--json`` the last line is ``{"sentences":
[{"text", "intent", "probabilities", "nearest", "similarity", ..., "relevance": {"verdict",
"score", "threshold", "message", ...}}], "accuracy"}`` (accuracy null unless the file
carries intents).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from igprm.support import print_json_line


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("interpret", help="show the intent each instruction is understood as")
    p.add_argument("texts", nargs="*", metavar="TEXT", help="instructions to interpret")
    p.add_argument("--model", default="synthetic",
                   help="synthetic or indoor (bundled), a reader .npz or a cost-model .pt (default synthetic)")
    p.add_argument("--file", help="one sentence a line, or a JSON object {intent: [sentences]}")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=run)


def read_sentence_file(path: str | Path, env: str) -> tuple[list[str], list[str] | None]:
    """(sentences, expected intents or None) from a text file (one sentence a line, blank
    lines skipped) or a ``{intent: [sentences]}`` JSON file."""
    from igprm.errors import InstructionError
    from igprm.instructions import load_instruction_file

    src = Path(path)
    try:
        content = src.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InstructionError(f"{src}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InstructionError(f"{src}: cannot read file ({exc})") from None
    if content.lstrip().startswith("{"):
        by_intent = load_instruction_file(src, env)
        texts = [t for ts in by_intent.values() for t in ts]
        expected = [k for k, ts in by_intent.items() for _ in ts]
        return texts, expected
    texts = [line.strip() for line in content.splitlines() if line.strip()]
    if not texts:
        raise InstructionError(f"{src}: no sentences")
    return texts, None


def run(args: argparse.Namespace) -> int:
    from igprm.errors import ParameterError
    from igprm.understanding.api import load_reader
    from igprm.understanding.relevance import assess_relevance

    if args.file and args.texts:
        raise ParameterError("give instructions as TEXT arguments or with --file, not both")
    if not args.file and not args.texts:
        raise ParameterError("give at least one instruction (TEXT ...) or --file FILE")
    reader = load_reader(args.model)
    expected = None
    texts = list(args.texts)
    if args.file:
        texts, expected = read_sentence_file(args.file, reader.env)
    results = reader.read(texts)
    verdicts = [assess_relevance(t, reader) for t in texts]
    rows = [{**r.to_dict(), "relevance": v.to_dict()} for r, v in zip(results, verdicts)]
    accuracy = None
    if expected is not None:
        for row, want in zip(rows, expected):
            row["expected"] = want
        accuracy = round(sum(r["intent"] == r["expected"] for r in rows) / len(rows), 4)
    for r, v in zip(results, verdicts):
        probs = ", ".join(f"{k} {p:.2f}" for k, p in r.probabilities.items())
        print(f"{r.text!r} -> {r.intent} ({probs}); nearest training sentence "
              f"{r.nearest!r} ({r.nearest_intent}, cosine {r.similarity:.2f})")
        print(f"    {v.verdict}: {v.message}")
    if accuracy is not None:
        print(f"accuracy {accuracy:.3f} over {len(rows)} sentences")
    if args.json:
        print_json_line({"sentences": rows, "accuracy": accuracy, "env": reader.env,
                         "embedder": reader.embedder_name})
    return 0
