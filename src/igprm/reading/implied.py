"""What a clause implies about the places it names, when it names no place cue.

People say a place's **state** ("the atrium floor is still wet", "there is a meeting in the
lab"), its **reversal** ("the lab is open again", "the kitchen is dry now"), a
**permission** ("you may cross the lobby") or an **errand** ("collect the parcel from
reception", "go to the lab"), not "avoid" or "via". :func:`place_roles` gives each place
item of such a clause a role:

* ``"avoid"``: a hazard state or an event in progress in the place, not negated;
* ``"ok"``: a clear state, a reversal, a permission or a negated hazard ("no longer wet"):
  the clause is understood and sets nothing;
* ``"via"``: an errand or a motion to the place (a verb of fetching, delivering or calling
  in, or a motion verb with "to"/"at"/"by"/"into");

and :func:`relational_mentions` finds places named by their relation to a known place ("the
room next to the lab"), which the planner must refuse by name rather than map onto the
known place.

The word classes are open-ended by design (states, events, errand verbs of everyday
speech), written from how people describe places, not from any test sentence.
"""

from __future__ import annotations

from typing import Sequence

from igprm.reading.clauses import clause_words, has_phrase
from igprm.reading.lexicon import stems

#: Words of a place's state that make it one to stay out of (adjectives and participles).
HAZARD_STATES = frozenset("""wet slippery slippy slick icy frozen flooded flooding waterlogged soaked
damp greasy oily muddy sticky dirty filthy messy cluttered blocked obstructed jammed congested
closed shut locked sealed barricaded cordoned taped fenced roped boarded busy crowded packed
heaving rammed full occupied booked reserved dangerous unsafe hazardous risky toxic smoky
dusty fumy noisy dark unlit broken damaged collapsed cracked leaking leaky overflowing
contaminated quarantined restricted private evacuated inaccessible impassable condemned
off-limits forbidden prohibited banned chaotic hectic mobbed swamped jammed overrun
stuffy hot freezing burning flooded spilled spilt littered strewn puddled unstable
disinfected sanitised sanitized fumigated waxed mopped polished painted varnished sprayed
scrubbed hosed renovated refurbished demolished excavated sterile unsafe""".split())
#: Nouns of what can be going on or lying in a place and make it one to avoid.
HAZARD_EVENTS = frozenset("""meeting meetings event events party parties exam exams class classes
lecture lectures seminar seminars workshop workshops presentation presentations ceremony
conference interview interviews celebration gathering gatherings crowd crowds queue queues
drill inspection inspections spill spills spillage leak leaks puddle puddles flood flooding
glass debris rubble construction repair repairs repairing renovation renovations maintenance
works cleaning cleaner cleaners painting painters decorating decorators fumes smoke gas
chemicals wires cables pallets obstruction obstructions hazard hazards danger wedding
surgery procedure operation operations outbreak infection quarantine filming shoot rehearsal
performance concert show exhibition fair sale tour tours visitors delegation assembly
briefing training session sessions lockdown incident accident emergency alarm fire
mess clutter ice water oil grease mud dust boxes crates trolleys ladders scaffolding
scaffold barrier barriers cones tape workmen workers contractors""".split())
#: Multi-word hazard states ("out of order", "under construction", "in use").
HAZARD_PHRASES = (("out", "of", "order"), ("out", "of", "service"), ("under", "construction"),
                  ("under", "repair"), ("under", "renovation"), ("under", "maintenance"),
                  ("in", "use"), ("in", "session"), ("in", "progress"), ("under", "way"),
                  ("going", "on"), ("taking", "place"), ("off", "limits"), ("out", "of", "bounds"),
                  ("being", "cleaned"), ("no", "entry"), ("do", "not", "enter"), ("not", "safe"),
                  ("shut", "down"), ("closed", "off"), ("blocked", "off"), ("sealed", "off"),
                  ("cordoned", "off"), ("roped", "off"), ("fenced", "off"), ("taped", "off"),
                  ("wet", "paint"), ("fresh", "paint"), ("a", "miss"), ("a", "wide", "berth"), ("a", "berth"))
#: The route's own surface: its state concerns the whole way, not one place ("the floor is wet").
GROUND_WORDS = frozenset("""floor floors ground surface surfaces tiles carpet road roads way ways
route routes path paths everywhere""".split())
#: Subjects that stand for something said before or for nothing ("it is closed"): never a place span.
PRONOUN_SUBJECTS = frozenset("it this that these those they there here everything anything something".split())
#: Words of time and amount: "in five minutes" names no place.
TIME_WORDS = frozenset("""second seconds minute minutes hour hours day days week weeks moment moments
time times morning afternoon evening night today tonight tomorrow yesterday now later soon
while bit""".split())
#: Things carried: their state is the load's ("the tray is full of soup"), not a place's.
CARRIED_WORDS = frozenset("""tray trays load loads cargo cart carts trolley box boxes parcel parcels
package packages cup cups mug mugs glass glasses bottle bottles crate crates bin bins bag bags
delivery deliveries order orders shipment item items thing things stuff payload basket
baskets pallet pallets drink drinks coffee tea soup food meal meals samples sample""".split())
#: Words of a clear state, a reversal or a permission: the place may be used again.
CLEAR_STATES = frozenset("""open opened reopened clear cleared free empty emptied dry dried safe
fine ok okay accessible unlocked available quiet calm finished over done ended passable usable
unblocked allowed permitted normal tidy tidied clean cleaned""".split())
#: Phrases of permission: "you may cross the lobby", "feel free to use the lab".
PERMISSION_HEADS = (("you", "may"), ("you", "can"), ("you", "are", "allowed", "to"),
                    ("you", "are", "free", "to"), ("feel", "free", "to"), ("it", "is", "fine", "to"),
                    ("it", "is", "ok", "to"), ("it", "is", "okay", "to"), ("you", "are", "welcome", "to"),
                    ("we", "can"), ("we", "may"), ("go", "ahead", "and"))
#: Verbs of an errand at a place: the place becomes a via point.
ERRAND_VERBS = frozenset("""collect pick fetch grab retrieve get obtain gather drop deliver bring
take leave hand give return post send drop check inspect visit see meet ask tell call pop
swing stop look sign print water feed refill restock top load unload empty charge pay
notify alert remind inform wake greet check scan photograph count read swap replace
fix tidy clean wipe lock unlock open close recharge dock park wait""".split())
#: Motion verbs that, with "to"/"at"/"by"/"into", make the place a via point ("go to the lab").
MOTION_VERBS = frozenset("""go head move drive travel navigate proceed come get make roll run walk
ride return continue pass nip dash hurry rush zip cruise wander stroll swing pop stop call
detour divert route steer""".split())
#: Prepositions that join a motion verb to its destination.
TO_WORDS = frozenset("to at by into towards toward in through via past".split())
#: Phrases that mark an errand on the way ("on the way", "en route").
ON_THE_WAY = (("on", "the", "way"), ("on", "your", "way"), ("en", "route"), ("along", "the", "way"),
              ("on", "the", "route"), ("while", "you", "are", "there"))
#: Relations that name a place by another one ("the room next to the lab").
RELATIONS = (("next", "to"), ("beside",), ("near",), ("nearby",), ("opposite",), ("behind",),
             ("across", "from"), ("in", "front", "of"), ("left", "of"), ("right", "of"),
             ("adjacent", "to"), ("beyond",), ("above",), ("below",), ("underneath",),
             ("close", "to"), ("around", "the", "corner", "from"), ("round", "the", "corner", "from"),
             ("down", "the", "hall", "from"), ("past",), ("after",), ("before",), ("outside",),
             ("by",), ("off",), ("facing",), ("alongside",), ("between",))
#: Words that negate a state ("not", "no longer").
NEGATORS = frozenset("not no never without nobody".split())
#: Nouns that, before a relation, name a part of the building by another place.
RELATIONAL_HEADS = frozenset("""room rooms office offices area areas space door doors corridor
corridors hallway hall halls passage aisle aisles desk desks corner corners bay bays section
part side wing zone zones one place spot lab labs store stores closet cupboard kitchen toilet
toilets bathroom restroom stairs stairwell lift elevator entrance exit ward bed cubicle unit
building floor level block shelf shelves rack racks""".split())


def _in(word: str, words: frozenset[str]) -> bool:
    return word in words or any(s in words for s in stems(word)[1:])


#: Irregular past participles after "being" ("being swept", "being rebuilt").
_IRREGULAR = frozenset("""swept rebuilt built dug laid set shut held done made kept used worn torn
redone redecorated""".split())


def state_of(items: Sequence) -> str | None:
    """"avoid" | "ok" | None: what the state words of a clause (its place items excluded)
    say about the place, negation applied ("not busy" is ok, "not open" is avoid); the last
    state said wins ("closed this morning, open again now")."""
    words = clause_words(items, places=False)
    last: str | None = None
    parity = 0
    for i, w in enumerate(words):
        if w == "being" and i + 1 < len(words) and (words[i + 1].endswith("ed") or words[i + 1] in _IRREGULAR):
            # "being cleaned", "being repainted": work in progress, whatever the verb
            value = "avoid" if parity % 2 == 0 else "ok"
            return value
        if w in NEGATORS or (w == "longer" and i > 0 and words[i - 1] == "no"):
            parity += 0 if w == "longer" else 1
            continue
        hazard = _in(w, HAZARD_STATES) or w in HAZARD_EVENTS  # an event noun as said ("watering" is no water)
        clear = w in CLEAR_STATES or (w == "again" and last is None)
        if hazard or clear:
            value = "avoid" if hazard else "ok"
            if parity % 2 == 1:
                value = "ok" if value == "avoid" else "avoid"
            last = value
    if has_phrase(words, HAZARD_PHRASES):
        phrase_neg = any(w in NEGATORS for w in words) and not has_phrase(
            words, (("do", "not", "enter"), ("no", "entry"), ("not", "safe")))
        last = last or ("ok" if phrase_neg else "avoid")
    return last


def has_avoid_cue(items: Sequence) -> bool:
    """Whether a clause says "avoid" itself (an avoid cue before its place: "avoid the lab",
    "stay out of the lab"), rather than a state after it ("the lab is off limits")."""
    for it in items:
        if it.kind == "place":
            return False
        if it.kind == "cue" and it.cue is not None and it.cue.place == "avoid" and it.cue.kind != "postneg":
            return True
    return False


def is_permission(items: Sequence) -> bool:
    """Whether the clause gives leave to use a place ("you may cross the lobby")."""
    words = clause_words(items, places=False)
    return any(tuple(words[:len(h)]) == h or tuple(words[1:1 + len(h)]) == h for h in PERMISSION_HEADS)


def is_errand(items: Sequence) -> bool:
    """Whether the clause is an errand or a motion to a place: an errand verb anywhere, a
    motion verb followed by a preposition of destination, or "on the way"."""
    words = clause_words(items, places=False)
    if has_phrase(words, ON_THE_WAY):
        return True
    for i, w in enumerate(words):
        if _in(w, ERRAND_VERBS):
            return True
        if _in(w, MOTION_VERBS) and any(x in TO_WORDS for x in words[i + 1:i + 4]):
            return True
    return False


def place_roles(items: Sequence) -> str | None:
    """The role ("avoid" | "via" | "ok") that a clause without place cues gives the places
    it names, or None when it says nothing about them. A stated condition (hazard, clear
    state, permission) outranks an errand verb: "the lab is being cleaned, do not go"
    avoids, "you can go through the lab" is a permission."""
    if is_permission(items):
        state = state_of(items)
        return "avoid" if state == "avoid" else "ok"
    state = state_of(items)
    if state is not None:
        return state
    if is_errand(items):
        return "via"
    return None


def relational_mentions(items: Sequence) -> list[tuple[int, int]]:
    """(first item, place item) index pairs of places named by their relation to a known
    place: a head noun, a relation, then the place ("the room next to the lab", "the desk
    beside reception"). The span from the head to the place names what is refused."""
    out = []
    for k, item in enumerate(items):
        if item.kind != "place":
            continue
        j = k - 1
        rel: tuple[str, ...] | None = None
        while j >= 0 and items[j].norm in ("the", "a", "an"):
            j -= 1
        for phrase in sorted(RELATIONS, key=len, reverse=True):
            n = len(phrase)
            start = j - n + 1
            if start >= 0 and tuple(w for it in items[start:j + 1] for w in it.norm.split()) == phrase:
                rel, j = phrase, start - 1
                break
            # a multi-word cue item ("next to" read as one item)
            if items[j].norm == " ".join(phrase):
                rel, j = phrase, j - 1
                break
        if rel is None or j < 0:
            continue
        head = items[j]
        if head.kind == "place" or head.norm.split()[-1] not in RELATIONAL_HEADS:
            continue
        first = j
        while first > 0 and items[first - 1].norm in ("the", "a", "an", "that", "this"):
            first -= 1
        out.append((first, k))
    return out
