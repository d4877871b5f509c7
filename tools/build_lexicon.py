"""Build src/igprm/reading/data/lexicon.json from hand-chosen seeds and WordNet 3.0.

Run once at build time (not shipped in the wheel; the run-time reader needs neither NLTK nor
WordNet):

    apt-get install wordnet-base wordnet-sense-index
    .venv/bin/pip install nltk
    .venv/bin/python tools/build_lexicon.py

What it does:

1. copies the Debian WordNet database (/usr/share/wordnet) into a temporary NLTK data
   folder (``corpora/wordnet``) and writes the ``lexnames`` file that neither package ships,
   parsed from ``man 5 lexnames``; NLTK reads it through ``NLTK_DATA``;
2. expands every seed word of :data:`SEEDS` (field, value, part of speech) with the lemmas of
   its first :data:`MAX_SENSES` synsets of that part of speech, their similar-tos (adjectives)
   and the lemmas of antonyms (to the opposite value), keeping single alphabetic words only;
3. keeps an expanded word only in its usual meaning (:func:`dominant`: the synset it came
   from is among its own first senses and its most frequent sense has the seed's part of
   speech), and drops a word that lands on two values of one field or is in :data:`BLOCK`;
   nouns and robot names are not expanded (their WordNet senses are mostly noise);
4. writes ``lexicon.json`` (``{"words": {word: [field, value, weight, source]}}``) and
   ``known_words.txt.gz``, every single-word WordNet lemma plus function words (the typo
   guard: a token that is an English word is never "corrected"), and ``verbs.txt.gz``, the
   words whose most frequent WordNet sense is a verb (a clause that starts with one is an
   instruction).
"""

from __future__ import annotations

import gzip
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "src" / "igprm" / "reading" / "data" / "lexicon.json"
KNOWN_OUT = OUT.with_name("known_words.txt.gz")
VERBS_OUT = OUT.with_name("verbs.txt.gz")
WORDNET_DIR = Path("/usr/share/wordnet")
MAX_SENSES = 2
#: Weight of a seed word and of a WordNet-expanded word (the reader's evidence strength);
#: robot verbs ("roll", "walk") only hint at the platform, so they weigh less than its names.
SEED_WEIGHT, WORDNET_WEIGHT, ROBOT_VERB_WEIGHT = 1.0, 0.8, 0.5
#: Things and people on board that only suggest care (a "passenger" may be in a rush).
SITUATIONAL = frozenset("passenger patient glass eggs cake soup coffee tea vase porcelain china "
                        "crockery".split())
SITUATIONAL_WEIGHT = 0.6

# field, value, part of speech ("a" adjective, "r" adverb, "v" verb, "n" noun) -> seed words
SEEDS: dict[tuple[str, str, str], tuple[str, ...]] = {
    ("passage", "wide", "a"): ("wide", "broad", "roomy", "spacious", "ample", "generous",
                               "large", "big", "airy", "expansive", "capacious", "commodious",
                               "vast", "huge", "sizable", "sizeable", "open", "uncluttered",
                               "unobstructed", "unconfined", "bulky", "visible"),
    ("passage", "wide", "n"): ("berth", "expanse", "boulevard",
                               "avenue", "thoroughfare", "highway", "motorway"),
    ("passage", "wide", "v"): ("widen", "broaden"),
    ("passage", "narrow", "a"): ("narrow", "tight", "cramped", "snug", "compact", "constricted",
                                 "skinny", "slim", "slender", "thin", "small", "tiny", "little", "confined",
                                 "pinched", "poky", "restricted", "minuscule", "teeny",
                                 "incommodious", "wee", "petite",
                                 "discreet", "inconspicuous", "stealthy", "hidden", "unnoticed",
                                 "unseen", "invisible", "secluded", "quiet"),
    ("passage", "narrow", "n"): ("slit", "crack", "crevice", "sliver", "keyhole", "chink",
                                 "bottleneck", "squeeze", "stealth", "cranny", "nook"),
    ("passage", "narrow", "v"): ("squeeze", "squish", "wriggle", "sneak", "slink", "tiptoe",
                                 "hide", "thread", "narrow", "constrict"),
    ("pace", "rapid", "a"): ("fast", "quick", "rapid", "speedy", "swift", "brisk", "hasty",
                             "urgent", "direct", "short", "express", "prompt", "immediate",
                             "late", "overdue", "efficient", "straight", "hurried"),
    ("pace", "rapid", "r"): ("fast", "quickly", "rapidly", "swiftly", "speedily", "hastily",
                             "urgently", "immediately", "directly", "promptly", "asap", "pronto",
                             "straight", "efficiently", "briskly"),
    ("pace", "rapid", "v"): ("hurry", "rush", "hasten", "speed", "race", "dash", "sprint",
                             "hustle", "zip", "zoom", "bolt", "scurry", "scramble", "expedite",
                             "accelerate", "run", "barrel"),
    ("pace", "rapid", "n"): ("hurry", "rush", "haste", "speed", "shortcut", "beeline",
                             "deadline", "urgency", "emergency", "hurry", "sprint", "dash"),
    ("pace", "careful", "a"): ("careful", "gentle", "slow", "cautious", "safe", "steady",
                               "smooth", "fragile", "delicate", "leisurely", "breakable",
                               "gingerly", "wary", "prudent", "soft", "unhurried", "measured",
                               "vigilant", "attentive", "watchful", "mindful", "precious",
                               "brittle", "flimsy", "tender", "sore", "injured", "stable"),
    ("pace", "careful", "r"): ("carefully", "gently", "slowly", "cautiously", "safely",
                               "steadily", "smoothly", "leisurely", "gingerly", "softly",
                               "lightly", "warily", "prudently"),
    ("pace", "careful", "v"): ("dawdle", "amble", "stroll", "crawl", "creep", "meander", "ease",
                               "tread", "mosey", "saunter", "dally", "linger", "worry", "mind",
                               "spill", "tip", "jolt", "jostle", "wobble", "topple", "shatter",
                               "slow", "bump", "care"),
    ("pace", "careful", "n"): ("care", "caution", "detour", "precaution", "passenger",
                               "patient", "glass", "eggs", "cake", "soup", "coffee", "tea",
                               "vase", "porcelain", "china", "crockery", "safety"),
    ("robot", "wheeled", "n"): ("wheel", "wheelchair", "cart", "trolley", "rover", "forklift",
                                "caster", "castor", "tire", "tyre", "scooter", "stroller",
                                "pram", "buggy", "wagon", "roomba", "tugger", "agv", "amr",
                                "skateboard", "dolly", "vehicle", "car", "truck", "wheelbarrow",
                                "bicycle", "tricycle", "gurney"),
    ("robot", "wheeled", "a"): ("wheeled", "wheely", "motorized", "motorised"),
    ("robot", "wheeled", "v"): ("roll", "wheel", "drive", "cruise", "trundle"),
    ("robot", "legged", "n"): ("leg", "quadruped", "biped", "hexapod", "humanoid", "walker",
                               "dog", "robodog", "pup", "puppy", "paw", "foot", "feet",
                               "spider", "insect", "knee", "ankle", "hoof", "toe", "limb"),
    ("robot", "legged", "a"): ("legged", "bipedal", "quadrupedal", "quadruped", "hexapodal"),
    ("robot", "legged", "v"): ("walk", "trot", "gallop", "scamper", "stride", "hop", "climb",
                               "march", "prance", "stomp", "lope", "clamber", "scurry"),
}
#: Words the expansion may not add (noisy senses) or that are too common to decide a field.
BLOCK = frozenset("""
minute narrow-minded nigh near dear approximate skinny-dip faithful penny-pinching stingy
tight-fitting mean stingy closelipped closemouthed secretive tightlipped buttoned-up rigorous
exact strict nasty low-down base mean bad little modest pocket-size pocket-sized
great big bad heavy large liberal full ample broad wide loose across afield
hard firm set fixed fast dissipated degenerate riotous libertine debauched profligate
loyal truehearted firm steadfast sound secure quick agile nimble spry warm immediate
prompt straightaway instantly now right forthwith at_once directly flat bluntly
ready speedy fleet immediate express
run go operate function work lead move die bleed scat scarper turn_tail lam hunt
campaign race break extend range play running guide draw feed bunk pass tend carry
ravel unravel melt black_market consort course prevail hold endure escape
easy soft balmy mild delicate diffident shy timid unassertive balmy lenient soft
drive force ride motor take repel get aim push labor labour tug beat
hurry rush haste hastiness hurriedness precipitation belt rush_along
mind heed listen obey thinker intellect brain head psyche nous judgment
tip top point lead tap crown fee gratuity summit peak hint steer wind confidential
care attention aid tending maintenance upkeep charge concern fear wish like handle
deal manage care_for caution caveat admonition monition warning forethought
patient affected_role participant
adjacent ambient appressed adpressed chummy circumferent contiguous imminent impendent next
proximate early scalelike clayey cloggy heavyset stocky thickset snowbound stormbound housebound
sure thorough skilled painful unpleasant sentimental protective evocative redolent reminiscent
resonant remindful diplomatic diplomatical politic suave glassy aerodynamic coldhearted heady
weak unconvincing unpersuasive lurk important significant convenient impractical invasive
distant through continuous uninterrupted explicit curtal momentary momentaneous posthumous
rugged unbreakable unstable uninjured dangerous economical competent effective businesslike
desperately lesser transparent tactful unimportant slosh splosh rhythmic rhythmical mensurable
mensural metrical conceal lightless unmarked
slow dull deadening boring dense dim dumb obtuse tedious ho-hum irksome wearisome
""".split())
#: Nouns/verbs "known" regardless (WordNet lacks function words).
EXTRA_KNOWN = """
the a an and or but not no nor of to in on at by for with from into onto over under through
via past around away off out up down is are was were be been being am do does did done
doesnt dont didnt isnt arent wasnt werent wont cant cannot shouldnt wouldnt couldnt mustnt
you your yours we our us they them their it its this that these those there here he she
his her my me i what which who whom whose when where why how than then so if as too very
just only also please pls plz thanks thank ok okay yes yeah hey hi else anyone anybody
anything anywhere everyone everybody everything everywhere nobody nothing nowhere someone
somebody something somewhere whatever whenever wherever whichever whoever whether while
until unless because since though although whereas yet nor either neither both each every
all any some many much more most less least few fewer several such own same other another
am im ive youre theyre were weve thats theres heres whats lets its id youd youll ill itll
can could would should shall will may might must need ought dare into onto upon within
without beneath beside besides between beyond toward towards against among amongst per
""".split()


def lexnames_from_man() -> str:
    """The 45-line ``lexnames`` file (number, name, category) parsed from ``man 5 lexnames``."""
    out = subprocess.run(["man", "5", "lexnames"], check=True, capture_output=True, text=True,
                         env={**os.environ, "MANWIDTH": "120"}).stdout
    category = {"noun": 1, "verb": 2, "adj": 3, "adv": 4}
    lines = []
    for match in re.finditer(r"^\s*(\d\d)\s+((noun|verb|adj|adv)\.\w+)", out, re.M):
        lines.append(f"{match.group(1)}\t{match.group(2)}\t{category[match.group(3)]}")
    if len(lines) != 45:
        sys.exit(f"expected 45 lexnames from the man page, got {len(lines)}")
    return "\n".join(lines) + "\n"


def wordnet_data_dir() -> Path:
    """A temporary NLTK data folder holding the Debian WordNet as ``corpora/wordnet``."""
    if not (WORDNET_DIR / "index.sense").is_file():
        sys.exit("WordNet not found: apt-get install wordnet-base wordnet-sense-index")
    tmp = Path(tempfile.mkdtemp(prefix="igprm-wordnet-"))
    target = tmp / "corpora" / "wordnet"
    shutil.copytree(WORDNET_DIR, target)
    (target / "lexnames").write_text(lexnames_from_man(), encoding="utf-8")
    return tmp


def senses(wn, word: str, pos: str) -> list:
    """The synsets of ``word`` with part of speech ``pos``, most frequent first (adjective
    satellites count as adjectives)."""
    return [s for s in wn.synsets(word) if s.pos() == pos or (pos == "a" and s.pos() == "s")]


def dominant(wn, word: str, synset, pos: str) -> bool:
    """Whether ``synset`` is among the :data:`MAX_SENSES` most frequent senses of ``word``
    and ``word``'s most frequent sense overall has part of speech ``pos`` (so a word joins
    only in its usual meaning: "minute" is not added from "narrow")."""
    all_senses = wn.synsets(word)
    if not all_senses:
        return False
    first_pos = "a" if all_senses[0].pos() == "s" else all_senses[0].pos()
    return first_pos == pos and synset in senses(wn, word, pos)[:MAX_SENSES]


def main() -> None:
    data_dir = wordnet_data_dir()
    os.environ["NLTK_DATA"] = str(data_dir)
    import nltk  # noqa: PLC0415 (needs NLTK_DATA first)

    if str(data_dir) not in nltk.data.path:  # nltk imported earlier read NLTK_DATA already
        nltk.data.path.insert(0, str(data_dir))
    from nltk.corpus import wordnet as wn  # noqa: PLC0415

    opposite = {"wide": "narrow", "narrow": "wide", "rapid": "careful", "careful": "rapid",
                "wheeled": "legged", "legged": "wheeled"}
    words: dict[str, list] = {}
    clashes: set[tuple[str, str]] = set()

    def add(word: str, field: str, value: str, weight: float, source: str) -> None:
        word = word.lower()
        if not re.fullmatch(r"[a-z]+", word) or (word in BLOCK and source != "seed"):
            return
        old = words.get(word)
        if old is None:
            words[word] = [field, value, weight, source]
        elif old[0] == field and old[1] != value:
            if old[3] == "seed" and source != "seed":
                return
            if source == "seed" and old[3] != "seed":
                words[word] = [field, value, weight, source]
                return
            clashes.add((word, field))
        elif old[0] != field and source == "seed" and old[3] != "seed":
            words[word] = [field, value, weight, source]

    for (field, value, pos), seeds in SEEDS.items():
        weight = ROBOT_VERB_WEIGHT if (field, pos) == ("robot", "v") else SEED_WEIGHT
        for seed in seeds:
            add(seed, field, value, SITUATIONAL_WEIGHT if seed in SITUATIONAL else weight, "seed")
    for (field, value, pos), seeds in SEEDS.items():
        if field == "robot" or pos == "n":
            continue  # robot names and nouns are listed by hand: their WordNet senses are noise
        for seed in seeds:
            for synset in senses(wn, seed, pos)[:MAX_SENSES]:
                related = [synset] + (synset.similar_tos() if pos == "a" else [])
                for rel in related:
                    for lemma in rel.lemmas():
                        if dominant(wn, lemma.name(), rel, pos):
                            add(lemma.name(), field, value, WORDNET_WEIGHT, f"wordnet:{seed}")
                if pos != "a":
                    continue
                for lemma in synset.lemmas():
                    for ant in lemma.antonyms():
                        if dominant(wn, ant.name(), ant.synset(), pos):
                            add(ant.name(), field, opposite[value], WORDNET_WEIGHT,
                                f"wordnet-antonym:{seed}")
    for word, field in clashes:
        if words.get(word, [None])[0] == field and words[word][3] != "seed":
            del words[word]
    known = sorted({name.lower() for name in wn.all_lemma_names() if re.fullmatch(r"[a-z]+", name)}
                   | set(EXTRA_KNOWN))
    payload = {
        "source": "hand-chosen seeds (tools/build_lexicon.py) expanded with WordNet 3.0 "
                  "(Princeton University), see SOURCE.md",
        "max_senses": MAX_SENSES,
        "words": dict(sorted(words.items())),
    }
    OUT.write_text(json.dumps(payload, ensure_ascii=False, separators=(",", ":")) + "\n",
                   encoding="utf-8")
    with gzip.GzipFile(KNOWN_OUT, "wb", mtime=0) as fh:  # mtime 0: the same bytes every build
        fh.write(("\n".join(known) + "\n").encode("utf-8"))
    verbs = sorted(w for w in known if (first := wn.synsets(w)) and first[0].pos() == "v")
    with gzip.GzipFile(VERBS_OUT, "wb", mtime=0) as fh:
        fh.write(("\n".join(verbs) + "\n").encode("utf-8"))
    shutil.rmtree(data_dir)
    by_source = {"seed": 0, "wordnet": 0}
    for entry in words.values():
        by_source["seed" if entry[3] == "seed" else "wordnet"] += 1
    print(f"wrote {OUT}: {len(words)} words ({by_source}), {len(known)} known words")


if __name__ == "__main__":
    main()
