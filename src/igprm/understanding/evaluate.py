"""Measured accuracy of the reader: structured readings on the reading corpora and paper
intents on the paper corpora's unseen splits (the table in docs/reading.md). It sits in
the understanding layer because the paper-intent figures use the embedding reader.

    .venv/bin/python -m igprm.understanding.evaluate            # prints the table
"""

from __future__ import annotations

import json
import statistics
import time
from typing import Any, Sequence

from igprm.envs import ENVS
from igprm.reading.grammar import DETERMINERS
from igprm.reading.reader import Reading, read


def _norm_names(names: Sequence[str]) -> list[str]:
    from igprm.instructions.corpus import normalise

    out = []
    for name in names:
        words = normalise(name).split()
        while words and words[0] in DETERMINERS:
            words.pop(0)
        out.append(" ".join(words))
    return out


def reading_matches(reading: Reading, gold: Any) -> bool:
    """Whether every field of ``reading`` equals the gold sentence's (places compared
    without case, punctuation and leading articles, in order; unknown places too when the
    sentence is read with places)."""
    if any(getattr(reading, f) != getattr(gold, f) for f in ("passage", "pace", "robot")):
        return False
    if _norm_names(reading.avoid) != _norm_names(gold.avoid) or _norm_names(reading.via) != _norm_names(gold.via):
        return False
    if gold.with_places and _norm_names(reading.unknown_places) != _norm_names(gold.unknown_places):
        return False
    return True


def read_gold(sentence: Any, places: Any) -> Reading:
    """The reading of a corpus sentence, with the corpus's places when it asks for them."""
    return read(sentence.text, places if sentence.with_places else None)


def reading_scores(split: str = "unseen") -> dict[str, Any]:
    """``{"acc", "negation_acc", "composite_acc", "typo_acc", "places_acc", "n", ...,
    "misses": [text, ...]}`` of the reader on the reading corpus ``split``."""
    from igprm.reading.corpus import load_reading_corpus

    corpus = load_reading_corpus(split)
    rows = corpus.split(split)
    hits = [reading_matches(read_gold(s, corpus.places), s) for s in rows]

    def share(mask: list[bool]) -> float | None:
        picked = [h for h, m in zip(hits, mask) if m]
        return round(sum(picked) / len(picked), 4) if picked else None

    return {"acc": share([True] * len(rows)), "n": len(rows),
            "negation_acc": share([s.negation for s in rows]), "negation_n": sum(s.negation for s in rows),
            "composite_acc": share([s.composite for s in rows]),
            "composite_n": sum(s.composite for s in rows),
            "typo_acc": share([s.typo for s in rows]),
            "places_acc": share([bool(s.avoid or s.via or s.unknown_places) for s in rows]),
            "misses": [s.text for s, h in zip(rows, hits) if not h]}


def paper_scores(env: str, variant: str = "ensemble") -> dict[str, Any]:
    """Paper-intent accuracy of ``variant`` ("reader", "embedding", "ensemble") on the
    extended corpus's unseen split of ``env``: ``{"acc", "negation_acc", "n", "fallback_share"}``."""
    from igprm.instructions import load_corpus
    from igprm.reading.intents import intent_of
    from igprm.understanding.ensemble import VARIANTS, paper_intent

    if variant not in VARIANTS:
        from igprm.errors import ParameterError

        raise ParameterError(f"unknown variant {variant!r}; expected one of {', '.join(VARIANTS)}")
    unseen = load_corpus(env).split("unseen")
    fell_back = 0
    if variant == "embedding":
        from igprm.understanding.api import bundled_reader

        got = [r.intent for r in bundled_reader(env).read([s.text for s in unseen])]
    elif variant == "reader":
        got = [intent_of(read(s.text), env)[0] for s in unseen]
    else:
        got = []
        for s in unseen:
            intent, _, source = paper_intent(read(s.text), env)
            got.append(intent)
            fell_back += source == "embedding"
    ok = [g == s.intent for g, s in zip(got, unseen)]
    neg = [o for o, s in zip(ok, unseen) if s.negation]
    return {"acc": round(sum(ok) / len(ok), 4), "n": len(ok),
            "negation_acc": round(sum(neg) / len(neg), 4) if neg else None, "negation_n": len(neg),
            "fallback_share": round(fell_back / len(ok), 4)}


def reading_ms(runs: int = 50) -> float:
    """Median ms to read one new sentence, warm (the lexicon loaded)."""
    read("warm up the reader with a narrow gap")
    times = []
    for i in range(runs):
        start = time.perf_counter()
        read(f"wheeled robot {i}, carefully, and keep to the wide corridors, not the kitchen")
        times.append((time.perf_counter() - start) * 1e3)
    return round(statistics.median(times), 3)


def table() -> dict[str, Any]:
    """Every figure of the docs table."""
    from igprm.understanding.ensemble import VARIANTS

    out: dict[str, Any] = {"reading_unseen": reading_scores("unseen"), "reading_seen": reading_scores("seen")}
    for variant in VARIANTS:
        out[variant] = {env: paper_scores(env, variant) for env in ENVS}
    out["reading_ms"] = reading_ms()
    return out


def main() -> None:
    """Print :func:`table` as JSON (the misses as lists)."""
    print(json.dumps(table(), indent=1))  # noqa: T201 (a command-line entry point)


if __name__ == "__main__":
    main()
