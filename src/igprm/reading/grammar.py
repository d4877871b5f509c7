"""The reader's grammar words: negation, dismissal and place cues, clause boundaries, step and
wall words, and multi-word phrases that carry a field value.

Everything is keyed by token tuples of the reader's normalised tokens (lower case,
contractions expanded: "don't" -> "do not"). :data:`PHRASES` is matched longest first.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Cue:
    """What a word or phrase does in its clause.

    ``kind`` is one of: ``field`` (sets ``field`` to ``value`` with ``weight``), ``neg``
    (negates what follows in its clause), ``postneg`` (negates what came before in its
    clause: "... is off limits"), ``dismiss`` (what follows does not matter: "never mind",
    "regardless of"), ``contrast`` (ends the clause and negates the next one's targets:
    "rather than", "instead of"), ``boundary``, ``skip`` (consumed, no effect: "a little");
    ``place`` is "avoid" or "via" when the cue also governs a following place name.
    """

    kind: str
    field: str | None = None
    value: str | None = None
    weight: float = 1.0
    place: str | None = None


def _f(field: str, value: str, weight: float = 1.0) -> Cue:
    return Cue("field", field, value, weight)


NEG = Cue("neg")
LOCALNEG = Cue("localneg")
OBJNEG = Cue("objneg", place="avoid")
IGNORE = Cue("ignore")
AVOID = Cue("neg", place="avoid")
VIA = Cue("skip", place="via")
POSTNEG = Cue("postneg", place="avoid")
DISMISS = Cue("dismiss")
POSTDISMISS = Cue("postdismiss")
CONTRAST = Cue("contrast")
BOUNDARY = Cue("boundary")
SKIP = Cue("skip")


def _phrases(spec: dict[str, Cue]) -> dict[tuple[str, ...], Cue]:
    return {tuple(key.split()): cue for key, cue in spec.items()}


#: Multi-word and single-word cues (the reader matches the longest first).
PHRASES: dict[tuple[str, ...], Cue] = _phrases({
    # negation (forward)
    "not": NEG, "no": NEG, "never": NEG, "without": NEG, "nor": CONTRAST, "neither": NEG,
    "none of": NEG, "nothing": NEG, "no need to": NEG, "no reason to": NEG, "stop": NEG,
    "quit": NEG, "cease": NEG, "refrain from": NEG, "rather not": NEG, "less": LOCALNEG,
    "hate": NEG, "dislike": NEG, "not too": LOCALNEG, "not so": LOCALNEG, "prevent": NEG,
    "forget": IGNORE, "forget about": IGNORE, "ignore": IGNORE, "disregard": IGNORE,
    "under no circumstances": NEG, "at no point": NEG, "no more": NEG, "anything but": CONTRAST,
    "leave the": NEG, "let the crowd have": NEG, "let people have": NEG, "let others have": NEG,
    "let them have": NEG, "minimise": LOCALNEG, "minimize": LOCALNEG, "reduce": LOCALNEG,
    "lessen": LOCALNEG, "fewer": LOCALNEG, "maximise": Cue("more"), "maximize": Cue("more"),
    "increase": Cue("more"), "more": SKIP,
    # avoid-phrases (negation + place)
    "avoid": AVOID, "skip": AVOID, "shun": AVOID, "dodge": AVOID, "evade": AVOID,
    "eschew": AVOID, "bypass": AVOID, "sidestep": AVOID, "steer clear of": AVOID,
    "stay clear of": AVOID, "keep clear of": AVOID, "clear of": AVOID, "away from": AVOID,
    "far from": AVOID, "far away from": AVOID, "farthest from": AVOID, "furthest from": AVOID,
    "as far as possible from": AVOID, "well away from": AVOID, "out of": AVOID, "stay off": AVOID,
    "keep off": AVOID, "steer around": OBJNEG, "go around": OBJNEG, "route around": OBJNEG,
    "around": OBJNEG, "round": OBJNEG, "keep out of": AVOID, "stay out of": AVOID, "do not enter": AVOID,
    "keep your distance from": AVOID, "distance from": AVOID, "spare": AVOID,
    "wide berth to": AVOID,
    # after what they govern
    "off limits": POSTNEG, "out of bounds": POSTNEG, "no go": POSTNEG, "forbidden": POSTNEG,
    "prohibited": POSTNEG, "banned": POSTNEG, "taboo": POSTNEG, "not allowed": POSTNEG,
    "not permitted": POSTNEG, "not an option": POSTNEG, "a no": POSTNEG, "closed": POSTNEG,
    "not welcome": POSTNEG, "a bad idea": POSTNEG, "are out": POSTNEG, "is out": POSTNEG,
    "not for you": POSTNEG, "not ok": POSTNEG, "not okay": POSTNEG, "is busy": POSTNEG,
    "are busy": POSTNEG, "reserved": POSTNEG, "are crowded": POSTNEG, "is crowded": POSTNEG,
    "are packed": POSTNEG, "is packed": POSTNEG, "is for people": POSTNEG,
    "are for people": POSTNEG, "is for pedestrians": POSTNEG, "are for pedestrians": POSTNEG,
    "for pedestrians": POSTNEG, "belong to people": POSTNEG, "are full of people": POSTNEG,
    "is full of people": POSTNEG, "is full of": POSTNEG, "are full of": POSTNEG,
    "is a hazard": Cue("field", "pace", "careful", 1.0),
    # dismissal: what follows does not matter
    "never mind": DISMISS, "no matter": DISMISS, "regardless of": DISMISS,
    "irrespective of": DISMISS, "do not care about": DISMISS, "does not matter": POSTDISMISS,
    "do not matter": POSTDISMISS, "not matter": POSTDISMISS, "not important": POSTDISMISS,
    "is irrelevant": POSTDISMISS, "are irrelevant": POSTDISMISS, "not a concern": POSTDISMISS,
    "not a priority": POSTDISMISS, "not an issue": POSTDISMISS,
    "do not worry about": DISMISS, "not worry about": DISMISS, "no worries about": DISMISS,
    "whatever": DISMISS, "irrelevant": DISMISS, "who cares": DISMISS, "nobody cares": DISMISS,
    "no one cares": DISMISS, "care about": SKIP, "cares about": SKIP, "care for": SKIP, "do not bother": DISMISS,
    "no need to bother": DISMISS, "not bother": DISMISS, "off the": OBJNEG, "do not fuss over": DISMISS, "do not fuss about": DISMISS,
    "not fuss over": DISMISS, "pay no attention to": DISMISS, "no need to think about": DISMISS,
    "do not think about": DISMISS, "or no": DISMISS, "do not stress about": DISMISS,
    "waste time": Cue("dismiss", "pace", "rapid", 0.8), "wasting time": Cue("dismiss", "pace", "rapid", 0.8),
    "free to": Cue("ok"), "no trouble": Cue("ok"), "no issue": Cue("ok"), "not a problem": Cue("ok"),
    "no obstacle": Cue("ok"), "harmless": Cue("ok"), "welcome to": Cue("ok"), "any": Cue("quant"), "every": Cue("quant"),
    "all": Cue("quant"), "either": DISMISS, "doesnt matter": POSTDISMISS,
    "fine": Cue("ok"), "ok": Cue("ok"), "okay": Cue("ok"), "no problem": Cue("ok"),
    "allowed": Cue("ok"), "acceptable": Cue("ok"),
    # contrast: ends the clause, negates the next targets
    "rather than": CONTRAST, "instead of": CONTRAST, "other than": CONTRAST,
    "but not": CONTRAST, "as opposed to": CONTRAST, "in place of": CONTRAST,
    "in preference to": CONTRAST, "in favour of": SKIP, "in favor of": SKIP,
    # clause boundaries
    "but": BOUNDARY, "yet": BOUNDARY, "although": BOUNDARY, "though": BOUNDARY,
    "however": BOUNDARY, "whereas": BOUNDARY, "while": BOUNDARY, "so": BOUNDARY,
    "because": BOUNDARY, "since": BOUNDARY, "unless": BOUNDARY, "then": BOUNDARY,
    "otherwise": BOUNDARY, "so that": BOUNDARY, "as long as": BOUNDARY, "if": BOUNDARY,
    "even if": BOUNDARY, "when": BOUNDARY, "instead": BOUNDARY,
    # via-phrases
    "through": VIA, "via": VIA, "by way of": VIA, "past": VIA, "go by": VIA, "pass by": VIA,
    "stop by": VIA, "stop at": VIA, "visit": VIA, "enter": VIA, "into": VIA, "across": VIA,
    "pass": VIA, "traverse": VIA, "cross": VIA, "go in": VIA, "swing by": VIA,
    "drop by": VIA, "check in at": VIA, "by": SKIP, "along": Cue("close"),
    # consumed phrases that would otherwise mislead
    "a little": SKIP, "a bit": SKIP, "a lot": SKIP, "little bit": SKIP, "no doubt": SKIP,
    "not only": SKIP, "of course": SKIP, "right now": _f("pace", "rapid"),
    "at all": SKIP, "a few": SKIP, "close to": Cue("close"), "hug": Cue("close"),
    "brush": Cue("close"), "skim": Cue("close"), "near": Cue("close", place="near"),
    "next to": Cue("close"), "anywhere near": Cue("close", place="near"), "nearby": SKIP,
    "as close as possible to": Cue("close"), "big deal": SKIP, "as well": SKIP,
    "keep that in mind": SKIP, "keep in mind": SKIP, "bear in mind": SKIP, "in mind": SKIP,
    "remember that": SKIP, "mind you": SKIP, "full of": SKIP, "out of their way": _f("passage", "narrow"),
    "floor it": _f("pace", "rapid"),
    "more clearance": _f("passage", "wide"), "plenty of clearance": _f("passage", "wide"),
    "most clearance": _f("passage", "wide"), "lots of clearance": _f("passage", "wide"),
    "keep your distance": _f("passage", "wide"), "time is tight": _f("pace", "rapid"),
    "time is short": _f("pace", "rapid"), "pick up the pace": _f("pace", "rapid"),
    "clock is ticking": _f("pace", "rapid"), "beat the clock": _f("pace", "rapid"),
    "get moving": _f("pace", "rapid"), "get going": _f("pace", "rapid"),
    # passage phrases
    "elbow room": _f("passage", "wide"), "wide berth": _f("passage", "wide"),
    "plenty of room": _f("passage", "wide"), "lots of room": _f("passage", "wide"),
    "more room": _f("passage", "wide"), "room to spare": _f("passage", "wide"),
    "be seen": _f("passage", "wide"), "show off": _f("passage", "wide"),
    "in plain sight": _f("passage", "wide"), "in full view": _f("passage", "wide"),
    "go big": _f("passage", "wide"), "slip through": _f("passage", "narrow"),
    "out of sight": _f("passage", "narrow"), "under the radar": _f("passage", "narrow"),
    "low profile": _f("passage", "narrow"), "out of the way": _f("passage", "narrow"),
    "out of peoples way": _f("passage", "narrow"), "out of everyones way": _f("passage", "narrow"),
    "thread the needle": _f("passage", "narrow"), "low traffic": _f("passage", "narrow"),
    "keep clearance": _f("passage", "wide"), "safe distance": _f("passage", "wide"),
    # pace phrases
    "as the crow flies": _f("pace", "rapid"), "in a hurry": _f("pace", "rapid"),
    "full speed": _f("pace", "rapid"), "full throttle": _f("pace", "rapid"),
    "top speed": _f("pace", "rapid"), "step on it": _f("pace", "rapid"),
    "on the double": _f("pace", "rapid"), "right away": _f("pace", "rapid"),
    "record time": _f("pace", "rapid"), "in a flash": _f("pace", "rapid"),
    "run for it": _f("pace", "rapid"), "no time to lose": _f("pace", "rapid"),
    "no time to waste": _f("pace", "rapid"), "in no time": _f("pace", "rapid"),
    "time is running out": _f("pace", "rapid"), "running out of time": _f("pace", "rapid"),
    "times running out": _f("pace", "rapid"), "every second counts": _f("pace", "rapid"),
    "every minute counts": _f("pace", "rapid"), "cut corners": _f("pace", "rapid"),
    "straight line": _f("pace", "rapid"), "least distance": _f("pace", "rapid"),
    "minimum distance": _f("pace", "rapid"), "minimal distance": _f("pace", "rapid"),
    "shortest distance": _f("pace", "rapid"), "pedal to the metal": _f("pace", "rapid"),
    "get a move on": _f("pace", "rapid"), "make haste": _f("pace", "rapid"),
    "as soon as possible": _f("pace", "rapid"), "without delay": _f("pace", "rapid"),
    "no delay": _f("pace", "rapid"), "chop chop": _f("pace", "rapid"),
    "behind schedule": _f("pace", "rapid"), "running late": _f("pace", "rapid"),
    "short on time": _f("pace", "rapid"), "pressed for time": _f("pace", "rapid"),
    "on the clock": _f("pace", "rapid"), "waiting": _f("pace", "rapid", 0.6),
    "low battery": _f("pace", "rapid", 0.8), "make a dash": _f("pace", "rapid"),
    "take your time": _f("pace", "careful"), "take its time": _f("pace", "careful"),
    "take their time": _f("pace", "careful"), "take our time": _f("pace", "careful"), "take it easy": _f("pace", "careful"),
    "take care": _f("pace", "careful"), "with care": _f("pace", "careful"),
    "easy does it": _f("pace", "careful"), "nice and easy": _f("pace", "careful"),
    "at a crawl": _f("pace", "careful"), "snails pace": _f("pace", "careful"),
    "snail pace": _f("pace", "careful"), "stay out of the way": _f("passage", "narrow"),
    "keep out of the way": _f("passage", "narrow"), "more space": _f("passage", "wide"),
    "plenty of space": _f("passage", "wide"), "lots of space": _f("passage", "wide"),
    "extra space": _f("passage", "wide"), "most space": _f("passage", "wide"),
    "breathing room": _f("passage", "wide"), "elbow space": _f("passage", "wide"),
    "most room": _f("passage", "wide"),
    "step free": _f("pace", "careful"), "play it safe": _f("pace", "careful"),
    "watch out": _f("pace", "careful"), "look out": _f("pace", "careful"),
    "on board": _f("pace", "careful", 0.6), "no hurry": _f("pace", "careful"),
    "no rush": _f("pace", "careful"), "slow down": _f("pace", "careful"),
    "smooth ride": _f("pace", "careful"), "scenic route": _f("pace", "careful"),
    "long way round": _f("pace", "careful"), "long way around": _f("pace", "careful"),
    "full bowl": _f("pace", "careful"), "full cup": _f("pace", "careful"),
    "full tray": _f("pace", "careful"), "is full": _f("pace", "careful", 0.8),
    "are full": _f("pace", "careful", 0.8), "flat route": _f("pace", "careful"),
    "level route": _f("pace", "careful"), "level ground": _f("pace", "careful"),
    "flat ground": _f("pace", "careful"), "sleeping": _f("pace", "careful", 0.6),
    # robot phrases
    "mobile base": _f("robot", "wheeled"), "delivery robot": _f("robot", "wheeled", 0.8),
    "robot vacuum": _f("robot", "wheeled"), "vacuum robot": _f("robot", "wheeled"),
    "pallet jack": _f("robot", "wheeled"), "differential drive": _f("robot", "wheeled"),
    "wheeled base": _f("robot", "wheeled"), "four legged": _f("robot", "legged"),
    "two legged": _f("robot", "legged"), "six legged": _f("robot", "legged"),
    "walking robot": _f("robot", "legged"), "robot dog": _f("robot", "legged"),
    "spider robot": _f("robot", "legged"),
})
#: Longest phrase length in :data:`PHRASES`.
MAX_PHRASE = max(len(k) for k in PHRASES)

#: Step-like obstacles of the indoor world: avoided -> careful, crossed or dismissed -> rapid.
STEP_WORDS = frozenset("""step steps stair stairs staircase stairway ledge ledges curb curbs kerb
kerbs threshold thresholds lip lips sill sills riser risers bump bumps obstacle obstacles block
blocks elevation platform platforms rise tile tiles hump humps drop drops""".split())
#: Size words that qualify a step as high or low (not a passage width then).
HIGH_WORDS = frozenset("high tall big large huge taller higher bigger larger raised".split())
LOW_WORDS = frozenset("low small little tiny short lower smaller minor shallow".split())
#: Verbs of crossing a step.
TRAVERSE_WORDS = frozenset("""cross climb climbing mount scale clamber hop jump step over handle
tackle take drive roll run walk bound go surmount stride straight directly across""".split())
#: Verbs that name crossing a step on their own: "don't make the AGV climb anything" is careful.
CLIMB_WORDS = frozenset("climb climbing clamber scale mount".split())
#: Words that always ask for care, negated or not ("don't spill", "every ledge is a hazard").
HARM_WORDS = frozenset("""bump bumping jolt jostle spill tip topple wobble shatter hazard danger
dangerous risk risky damage scratch fragile breakable hurt injure jar""".split())
#: Second meanings of lexicon words: a galloping robot is legged and in a hurry.
ALSO: dict[str, tuple[str, str, float]] = {
    "gallop": ("pace", "rapid", 0.6), "scamper": ("pace", "rapid", 0.6),
    "scurry": ("pace", "rapid", 0.6), "trot": ("pace", "rapid", 0.4),
    "tiptoe": ("pace", "careful", 0.6), "creep": ("passage", "narrow", 0.0),
}
#: Nouns of a passage's width ("maximise the width") and of a route's length ("minimise the distance").
WIDTH_NOUNS = frozenset("width widths size sizes breadth clearance margin margins".split())
#: Quantity words that scale the next width or length noun up or down ("the greatest clearance").
SCALE_UP = frozenset("greatest most more maximum max maximal largest biggest bigger larger extra".split())
SCALE_DOWN = frozenset("least less minimum min minimal smallest fewest lowest".split())
LENGTH_NOUNS = frozenset("distance length time travel detour detours metres meters".split())
#: Question words after which a negated or dismissed clause says "any will do".
QUESTION_WORDS = frozenset("which how whether what".split())
#: Walls and obstacles: kept away from -> wide passages; hugged -> narrow ones.
WALL_WORDS = frozenset("wall walls obstacle obstacles edge edges sides side".split())
#: Nouns that name parts of the route, not places.
STRUCTURE_WORDS = frozenset("""gap gaps passage passages corridor corridors hallway hallways opening openings doorway doorways door doors aisle aisles route routes path paths way ways
space spaces spot spots slot slots crossing crossings lane lanes walkway walkways gangway
gangways one ones bit bits stuff thing things it them there here everything anything people
crowd crowds traffic part parts section sections middle centre center left right end goal start
target destination width size breadth line lines gate gates channel channels entrance
entrances pathway pathways track tracks option options choice choices alternative point points""".split()) | STEP_WORDS | WALL_WORDS
#: Pronouns that can stand for an earlier target ("stay clear of them").
PRONOUNS = frozenset("them those these it that ones".split())
#: Determiners skipped at the start of a place name.
DETERMINERS = frozenset("the a an this that these those our my your his her their its any some teh "
                        "most more least very".split())
#: Words that end a place name.
NAME_STOP = frozenset("""to for on at in with from and or today tonight now please again first
too also altogether entirely completely is are was were be please because so if when while
then as of thanks thank under near beside behind during after before until except by next
unless without""".split())
#: Indefinite pronouns: "stay away from anything spacious" (not the head of a name).
INDEFINITES = frozenset("anything everything something anywhere everywhere somewhere any".split())
#: Copulas: "X is not ..." negates both X and what follows.
COPULAS = frozenset("is are was were be being am".split())
#: Words that start a new clause after "and"/"or".
CLAUSE_STARTS = frozenset("""take use go keep stay pick choose prefer head move drive walk be make
get follow pass avoid skip do dont never please you it we i they let try aim stick hug squeeze
slip thread cross climb roll run hurry rush send bring carry steer route travel navigate go
plan find stop look watch mind treat ease leave head cruise zip favour favor opt stride
choose ignore forget disregard""".split())
#: Clause-initial words that make a clause an instruction besides any verb (its evidence
#: weighs more); pronouns and auxiliaries never do.
IMPERATIVES = CLAUSE_STARTS - frozenset("you it we i they please do dont never".split())
NOT_IMPERATIVE = frozenset("you it we i they is are was were be do does did can could would should "
                           "will may might must have has had need needs".split())
#: Words that may carry an earlier clause's place cue over to a bare list ("..., then the lab").
LIST_WORDS = frozenset("then and also too as well plus finally after that".split())
#: Words skipped when looking for a clause's first verb.
LEAD_WORDS = frozenset("please just always only now so then and hey robot ok okay alright".split())
#: Words that start a clause set in time against its neighbour ("after collecting the keys",
#: "before you go to the lab"): the reader orders via places by them.
ORDER_STARTS = frozenset("after before once".split())
#: Subjects that may follow an :data:`ORDER_STARTS` word ("after you ...").
SUBJECTS = frozenset("you we i it the robot".split())
#: Evidence weight multiplier of an instruction clause.
IMPERATIVE_BOOST = 1.5
