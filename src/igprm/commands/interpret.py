"""``igprm interpret``: what each instruction is understood as, before the robot moves.

    igprm interpret --model synthetic "squeeze through the small gaps"
    igprm interpret --model indoor --file sentences.txt --json
    igprm interpret --model building --regions rooms.yaml "stay out of the kitchen"

Every sentence gets its structured reading (:func:`igprm.reading.read`: passage, pace,
robot, avoid, via, with confidences and evidence); ``--regions`` names the known places
(a regions file, :func:`igprm.regions.load_regions`). For the paper's models (synthetic,
indoor and their checkpoints) each sentence is read once (:func:`igprm.costs.make_request`)
and interpreted exactly as the planner reports it (:meth:`igprm.CostModel.interpret`): the
intent is derived from the reading, with the model's embedding reader filling fields the
sentence leaves unsaid (:func:`igprm.understanding.ensemble.paper_intent`); a reader file
(``.npz``) gives its embedding readout beside the reading. For ``--model building`` the
intent is the reading key, and a labelled file's keys are reading keys ("wide+careful").

``--file`` holds one sentence a line, or the JSON object ``{intent: [sentences]}`` that
``igprm evaluate --instructions`` takes (then the accuracy is reported too). Every sentence
gets the planner's verdict, the same for every model (:func:`igprm.costs.gating.refusal`):
``refusal`` is null when it would be planned, else the one-line reason (the clause not
understood, the unknown place, the ambiguity). The paper models also report the embedding
relevance score (:mod:`igprm.understanding.relevance`; informative, it refuses nothing).
With ``--json`` the last line is ``{"sentences": [{"text", "intent", "probabilities",
"reading", "refusal", "intent_source", "embedding_intent", "nearest", "similarity", ...,
"relevance": {"verdict", "score", "threshold", "message", ...}}], "accuracy"}`` (accuracy
null unless the file carries intents; for ``building`` each sentence is ``{"text",
"intent", "reading", "refusal"}``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from igprm.support import print_json_line


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("interpret", help="show the intent each instruction is understood as")
    p.add_argument("texts", nargs="*", metavar="TEXT", help="instructions to interpret")
    p.add_argument("--model", default="synthetic",
                   help="synthetic, indoor or building (bundled), a reader .npz or a cost-model .pt "
                        "(default synthetic)")
    p.add_argument("--regions", help="regions file naming the map's places (YAML, GeoJSON, label image)")
    p.add_argument("--file", help="one sentence a line, or a JSON object {intent: [sentences]}")
    p.add_argument("--max-speed", type=float, metavar="M/S",
                   help="the robot's maximum speed: speeds said in m/s become percents of it")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=run)


def read_sentence_file(path: str | Path, env: str) -> tuple[list[str], list[str] | None]:
    """(sentences, expected intents or None) from a text file (one sentence a line, blank
    lines skipped) or a ``{intent: [sentences]}`` JSON file."""
    from igprm.envs import INTENTS, check_env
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
        by_intent = load_instruction_file(src, env, INTENTS[check_env(env)])
        texts = [t for ts in by_intent.values() for t in ts]
        expected = [k for k, ts in by_intent.items() for _ in ts]
        return texts, expected
    texts = [line.strip() for line in content.splitlines() if line.strip()]
    if not texts:
        raise InstructionError(f"{src}: no sentences")
    return texts, None


def load_reader_arg(model: str):  # -> igprm.understanding.reader.Reader
    """The reader ``--model`` names: an environment, a reader file (as
    :func:`igprm.understanding.api.load_reader` reads them) or a cost-model checkpoint
    (``.pt``: the reader of its embedder and environment)."""
    from igprm.understanding.api import load_reader, reader_for

    if Path(model).suffix != ".pt":
        return load_reader(model)
    from igprm.envs import ENVS
    from igprm.errors import ModelError
    from igprm.model.checkpoint import read_checkpoint

    payload = read_checkpoint(model)
    env = payload.get("data", {}).get("env")
    if env not in ENVS:
        raise ModelError(f"checkpoint {str(model)!r} records no environment, so no reader fits it")
    return reader_for(str(payload["embedder"]["name"]), env)


def load_places(path: str | None) -> object | None:
    """The regions of ``--regions`` (an object with ``place_names()``), or None."""
    if path is None:
        return None
    from igprm.errors import ParameterError

    try:
        from igprm.regions import load_regions
    except ImportError as exc:
        raise ParameterError(f"--regions needs igprm.regions, which cannot be imported here ({exc})") from None
    return load_regions(path)


def _reading_line(reading: object) -> str:
    from igprm.reading import Reading

    assert isinstance(reading, Reading)
    said = [f"{k} {v}" for k, v in reading.fields().items() if v is not None]
    said += [f"{k} {', '.join(getattr(reading, k))}" for k in ("avoid", "via") if getattr(reading, k)]
    if reading.clearance_m is not None:
        said.append(f"clearance {reading.clearance_m:g} m")
    said += [f"{m:g} m from {name}" for name, m in reading.margins.items()]
    said += [f"zone {z.place or 'whole route'}: {z.pace or 'pace unsaid'}"
             + (f", {z.speed:g} % speed" if z.speed is not None else "") for z in reading.zones]
    line = "    reading: " + ("; ".join(said) or "nothing said about passage, pace, robot or places")
    if reading.ambiguous:
        line += f" (said both ways: {', '.join(reading.ambiguous)})"
    if reading.unknown_places:
        line += f"; unknown places: {', '.join(reading.unknown_places)}"
    if reading.problems:
        line += f"; problems: {'; '.join(reading.problems)}"
    if reading.not_understood:
        line += f"; not understood: {', '.join(map(repr, reading.not_understood))}"
    return line


def _verdict_line(refusal: str | None) -> str:
    return f"    refused: {refusal}" if refusal else "    planned as read"


def _requests(texts: list[str], places: object | None, max_speed: float | None = None) -> list:
    """One :class:`igprm.costs.Request` per sentence: each is read once, with the places."""
    from igprm.costs import make_request
    from igprm.embed.base import check_instructions

    return [make_request(t, regions=places, max_speed=max_speed) for t in check_instructions(texts)]


def run_building(args: argparse.Namespace, texts: list[str], places: object | None) -> int:
    """``--model building``: readings (the intent is the reading key); a labelled file's keys
    are reading keys."""
    from igprm.reading.fields import reading_key

    expected = None
    if args.file:
        texts, expected = read_sentence_file(args.file, "building")
    from igprm.costs.gating import refusal

    requests = _requests(texts, places, getattr(args, "max_speed", None))
    readings = [r.reading for r in requests]
    rows = [{"text": q.text, "intent": reading_key(q.reading.fields()), "reading": q.reading.to_dict(),
             "refusal": refusal(q)} for q in requests]
    accuracy = None
    if expected is not None:
        for row, want in zip(rows, expected):
            row["expected"] = want
        accuracy = round(sum(r["intent"] == r["expected"] for r in rows) / len(rows), 4)
    for r, row in zip(readings, rows):
        print(f"{r.text!r}")
        print(_reading_line(r))
        print(_verdict_line(row["refusal"]))
    if accuracy is not None:
        print(f"accuracy {accuracy:.3f} over {len(rows)} sentences")
    if args.json:
        print_json_line({"sentences": rows, "accuracy": accuracy, "env": "building"})
    return 0


def _paper_rows(args: argparse.Namespace, texts: list[str], places: object | None) -> tuple[list, list, str, str]:
    """(rows, requests, env, embedder) of the paper's models: a bundled model or checkpoint
    interprets through its cost model (:meth:`igprm.CostModel.interpret`, the planner's
    interpretation); a reader file through its embedding reader."""
    from igprm.costs.gating import refusal
    from igprm.understanding.relevance import assess_relevance

    requests = _requests(texts, places, getattr(args, "max_speed", None))
    if Path(args.model).suffix == ".npz":  # a reader file: no cost network, its readout only
        from igprm.understanding.ensemble import paper_intent

        reader = load_reader_arg(args.model)
        rows = []
        for req, r in zip(requests, reader.read([q.text for q in requests])):
            intent, probabilities, source = paper_intent(req.reading, reader.env, lambda _text, r=r: r)
            rows.append({**r.to_dict(), "intent": intent, "probabilities": probabilities, "intent_source": source,
                         "embedding_intent": r.intent, "reading": req.reading.to_dict(), "refusal": refusal(req),
                         "relevance": assess_relevance(req.text, reader).to_dict()})
        return rows, requests, reader.env, reader.embedder_name
    from igprm.costs import LearnedCost
    from igprm.model.resolve import resolve_model

    model, _ = resolve_model(args.model)
    source = LearnedCost(model)
    rows = [{**source.interpretation(req), "refusal": refusal(req),
             "relevance": assess_relevance(req.text, model).to_dict()} for req in requests]
    return rows, requests, model.env, model.embedder_name


def run(args: argparse.Namespace) -> int:
    from igprm.errors import ParameterError

    if args.file and args.texts:
        raise ParameterError("give instructions as TEXT arguments or with --file, not both")
    if not args.file and not args.texts:
        raise ParameterError("give at least one instruction (TEXT ...) or --file FILE")
    places = load_places(args.regions)
    if args.model == "building":
        return run_building(args, list(args.texts), places)
    expected = None
    texts = list(args.texts)
    if args.file:
        env = load_reader_arg(args.model).env if Path(args.model).suffix in (".npz", ".pt") else args.model
        texts, expected = read_sentence_file(args.file, env)
    rows, requests, env, embedder = _paper_rows(args, texts, places)
    accuracy = None
    if expected is not None:
        for row, want in zip(rows, expected):
            row["expected"] = want
        accuracy = round(sum(r["intent"] == r["expected"] for r in rows) / len(rows), 4)
    for row, req in zip(rows, requests):
        probs = ", ".join(f"{k} {p:.2f}" for k, p in (row.get("probabilities") or {}).items())
        print(f"{req.text!r} -> {row['intent']} ({probs}); nearest training sentence "
              f"{row.get('nearest')!r} ({row.get('nearest_intent')}, cosine {row.get('similarity', 0.0):.2f})")
        print(_reading_line(req.reading))
        print(_verdict_line(row["refusal"]))
        print(f"    embedding relevance {row['relevance']['verdict']}: {row['relevance']['message']}")
    if accuracy is not None:
        print(f"accuracy {accuracy:.3f} over {len(rows)} sentences")
    if args.json:
        print_json_line({"sentences": rows, "accuracy": accuracy, "env": env, "embedder": embedder})
    return 0
