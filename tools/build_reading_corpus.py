"""Build src/igprm/instructions/data/reading_seen.json: template sentences with their gold
structured reading (the seen split of the reading corpus; the unseen split,
reading_unseen.json, is hand-written).

    .venv/bin/python tools/build_reading_corpus.py [--seed 2026] [--per-frame 6]

Each frame below is a format string with slots filled from the lists of :data:`SLOTS`
(seeded ``numpy`` generator) and a gold reading built from the values it was filled with:
``{adj}`` is a passage word of the frame's value, ``{opp}`` one of the other value (said
under a negation, so the gold keeps the frame's value), ``{adv}`` / ``{pace_opp}`` likewise
for pace, ``{robot}`` a robot name, ``{place}`` / ``{place2}`` place names (half the
place sentences are read with the corpus's place table, whose aliases appear in them).
A sentence that repeats an earlier one, or whose word set has Jaccard > 0.8 with a sentence
of the unseen split, is skipped.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from igprm.instructions.corpus import normalise

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "src" / "igprm" / "instructions" / "data"
OUT = DATA / "reading_seen.json"

SLOTS: dict[str, dict[str, list[str]]] = {
    "adj": {"wide": ["wide", "broad", "roomy", "spacious", "ample", "generous", "open", "large"],
            "narrow": ["narrow", "tight", "cramped", "slim", "skinny", "small", "confined", "thin"]},
    "adv": {"careful": ["slowly", "carefully", "gently", "cautiously", "steadily", "softly"],
            "rapid": ["quickly", "fast", "swiftly", "urgently", "promptly", "hastily"]},
    "pace_verb": {"careful": ["rush", "hurry", "speed up", "race"],
                  "rapid": ["dawdle", "linger", "crawl", "dally"]},
    "robot": {"wheeled": ["wheelchair", "cart", "rover", "trolley", "AGV", "forklift", "wheeled robot",
                          "scooter"],
              "legged": ["quadruped", "robot dog", "hexapod", "biped", "humanoid", "legged robot",
                         "walker"]},
}
NOUNS = ["gaps", "passages", "corridors", "openings", "doorways", "crossings", "aisles"]
STEPS = ["steps", "ledges", "kerbs", "stairs", "thresholds"]
PLACES = {"kitchen": ["kitchenette"], "server room": ["data room"], "lobby": ["foyer", "entrance hall"],
          "loading dock": [], "cafeteria": ["canteen"], "lab": ["laboratory"],
          "storage room": ["storeroom"], "reception": ["front desk"], "main hall": []}
FREE_PLACES = ["workshop", "atrium", "library", "office", "gym", "garage", "mail room", "archive"]
POLITE = ["", "please ", "kindly ", "now "]
ENDS = [".", "!", ", thanks.", ""]
OPP = {"wide": "narrow", "narrow": "wide", "careful": "rapid", "rapid": "careful"}

# (frame, field of {adj}/{adv} value or None, negation, kind)
PASSAGE_FRAMES = [
    ("{pol}keep to the {adj} {noun}{end}", False),
    ("{pol}stick with {adj} {noun}{end}", False),
    ("{adj} {noun} are what I want{end}", False),
    ("{pol}plot a path along the {adj} {noun}{end}", False),
    ("{pol}do not use the {opp} {noun}{end}", True),
    ("{pol}stay away from {opp} {noun}{end}", True),
    ("no {opp} {noun} this time{end}", True),
    ("{adj} {noun} rather than {opp} ones{end}", True),
]
PACE_FRAMES = [
    ("{pol}move {adv}{end}", False),
    ("{pol}travel {adv} to the goal{end}", False),
    ("{adv}, all the way{end}", False),
    ("{pol}do not {pace_verb}{end}", True),
    ("there is no need to {pace_verb}{end}", True),
]
ROBOT_FRAMES = [
    ("{pol}plan for a {robot}{end}", False),
    ("the {robot} is on duty today{end}", False),
]
STEP_FRAMES = {  # value of pace, frame, negation
    "careful": [("the {robot} must keep clear of the {step}{end}", True),
                ("{pol}do not let the {robot} cross any {step}{end}", True)],
    "rapid": [("the {robot} may go straight over the {step}{end}", False),
              ("{pol}ignore the {step}, {robot}{end}", True)],
}
COMPOSITE_FRAMES = [
    ("{robot}, {adv}, through the {adj} {noun}{end}", False),
    ("{pol}send the {robot} {adv} and keep to {adj} {noun}{end}", False),
    ("{pol}move the {robot} {adv}, avoiding {opp} {noun}{end}", True),
]
PLACE_FRAMES = [  # frame, avoid slots, via slots, negation
    ("{pol}keep out of the {place}{end}", ["place"], [], True),
    ("{pol}head via the {place}{end}", [], ["place"], False),
    ("the {place} is closed to you today{end}", ["place"], [], True),
    ("{pol}go via the {place} and avoid the {place2}{end}", ["place2"], ["place"], True),
    ("{pol}take the {robot} {adv} past the {place}{end}", [], ["place"], False),
]


def pick(rng: np.random.Generator, items: list[str]) -> str:
    return items[int(rng.integers(len(items)))]


def finish(text: str) -> str:
    text = " ".join(text.split())
    return text[0].upper() + text[1:]


def tokens(text: str) -> set[str]:
    return set("".join(c if c.isalnum() else " " for c in text.lower()).split())


def entry(text: str, **gold) -> dict:
    base = {"text": finish(text), "split": "seen", "passage": None, "pace": None, "robot": None,
            "avoid": [], "via": [], "source": "template"}
    base.update(gold)
    return base


def generate(seed: int, per_frame: int) -> list[dict]:
    rng = np.random.default_rng(seed)
    out: list[dict] = []
    common = lambda: {"pol": pick(rng, POLITE), "end": pick(rng, ENDS), "noun": pick(rng, NOUNS)}  # noqa: E731
    for value in ("wide", "narrow"):
        for frame, neg in PASSAGE_FRAMES:
            for _ in range(per_frame):
                s = frame.format(adj=pick(rng, SLOTS["adj"][value]), opp=pick(rng, SLOTS["adj"][OPP[value]]), **common())
                out.append(entry(s, passage=value, negation=neg))
    for value in ("careful", "rapid"):
        for frame, neg in PACE_FRAMES:
            for _ in range(per_frame):
                s = frame.format(adv=pick(rng, SLOTS["adv"][value]), pace_verb=pick(rng, SLOTS["pace_verb"][value]),
                                 **common())
                out.append(entry(s, pace=value, negation=neg))
    for robot in ("wheeled", "legged"):
        for frame, neg in ROBOT_FRAMES:
            for _ in range(per_frame):
                out.append(entry(frame.format(robot=pick(rng, SLOTS["robot"][robot]), **common()),
                                 robot=robot, negation=neg))
        for pace, frames in STEP_FRAMES.items():
            for frame, neg in frames:
                for _ in range(per_frame):
                    s = frame.format(robot=pick(rng, SLOTS["robot"][robot]), step=pick(rng, STEPS), **common())
                    out.append(entry(s, robot=robot, pace=pace, negation=neg))
    for frame, neg in COMPOSITE_FRAMES:
        for _ in range(per_frame * 2):
            robot, passage, pace = pick(rng, ["wheeled", "legged"]), pick(rng, ["wide", "narrow"]), \
                pick(rng, ["careful", "rapid"])
            s = frame.format(robot=pick(rng, SLOTS["robot"][robot]), adv=pick(rng, SLOTS["adv"][pace]),
                             adj=pick(rng, SLOTS["adj"][passage]), opp=pick(rng, SLOTS["adj"][OPP[passage]]),
                             **common())
            out.append(entry(s, robot=robot, passage=passage, pace=pace, negation=neg))
    for frame, avoid_slots, via_slots, neg in PLACE_FRAMES:
        for i in range(per_frame * 2):
            with_table = i % 2 == 0
            if with_table:
                names = list(PLACES)
                first, second = rng.choice(len(names), size=2, replace=False)
                canon = {"place": names[first], "place2": names[second]}
                said = {k: pick(rng, [v, *PLACES[v]]) for k, v in canon.items()}
            else:
                first, second = rng.choice(len(FREE_PLACES), size=2, replace=False)
                canon = said = {"place": FREE_PLACES[first], "place2": FREE_PLACES[second]}
            robot, pace = pick(rng, ["wheeled", "legged"]), pick(rng, ["careful", "rapid"])
            uses_robot = "{robot}" in frame
            s = frame.format(robot=pick(rng, SLOTS["robot"][robot]), adv=pick(rng, SLOTS["adv"][pace]),
                             **said, **common())
            gold = {"avoid": [canon[k] for k in avoid_slots], "via": [canon[k] for k in via_slots],
                    "negation": neg}
            if uses_robot:
                gold.update(robot=robot, pace=pace)
            if with_table:
                gold["with_places"] = True
            out.append(entry(s, **gold))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--per-frame", type=int, default=6)
    args = parser.parse_args()
    unseen = json.loads((DATA / "reading_unseen.json").read_text(encoding="utf-8"))["sentences"]
    unseen_sets = [tokens(e["text"]) for e in unseen]
    kept, seen = [], set()
    for e in generate(args.seed, args.per_frame):
        key = normalise(e["text"])
        words = tokens(e["text"])
        if key in seen or any(len(words & u) / len(words | u) > 0.8 for u in unseen_sets):
            continue
        seen.add(key)
        if not e.get("negation"):
            e.pop("negation", None)
        kept.append(e)
    doc = {"description": "Structured readings, seen split: template sentences made by "
                          "tools/build_reading_corpus.py (frames and slot lists there); see docs/reading.md.",
           "corpus": "reading", "generator": {"seed": args.seed, "per_frame": args.per_frame},
           "places": PLACES, "sentences": kept}
    OUT.write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"wrote {OUT}: {len(kept)} sentences")


if __name__ == "__main__":
    main()
