"""Whether each clause of a sentence was understood: read, filler, or not understood.

The rule of the product: every clause is read into a field, or is a pleasantry or filler
("please", "thanks", "if you can"), or is reported as not understood; a sentence with a
route-relevant clause that is not understood, or with nothing about the route at all, is
refused (:mod:`igprm.costs.gating`). This module holds the word classes that decide what a
clause the field reader found nothing in is:

* :func:`is_filler`: only pleasantries, filler and address words;
* :func:`is_goal_talk`: route talk that sets nothing ("then head to the goal", "go");
* :func:`is_question`: a question rather than a request ("is the lab open?" asks, "could
  you avoid the lab?" requests);
* :func:`route_relevant`: whether a clause not understood is about the route (names a
  place, a part of the building, a motion or a manner of moving), so the sentence must be
  refused rather than planned without it.
"""

from __future__ import annotations

from typing import Sequence

from igprm.reading.clauses import clause_words, has_phrase
from igprm.reading.lexicon import stems

#: Pleasantries, filler and address words: a clause of only these is neither read nor refused.
FILLER_WORDS = frozenset("""please pls plz kindly thanks thank thankyou ty cheers ta much very
so a lot you if can could possible possibly when whenever ready able ok okay alright right
sure great good cool nice fine hi hello hey robot buddy mate friend pal there yes yeah yep
um uh er oh well now then just and also the for me us be would will mind do that is
appreciated appreciate love it lovely brilliant perfect awesome sir madam folks team all
again as usual today tonight this time quick question note fyi btw heads up""".split())
#: Route talk that sets no field: motion verbs, the goal and their glue words.
GOAL_WORDS = frozenset("""go head move drive travel navigate proceed get make come roll set off
start continue carry on your way route path trip plan find to towards toward the a an goal
destination target end endpoint finish finishing point spot location position pose there
it here back home over up down along then and now please just straight directly ahead let
us let's lets get going begin off way out before after once you we leave leaving set""".split())
#: Words of the route: parts of the building, motions and manners of moving. A clause not
#: understood that holds one is about the route (refused), else it is not (noted only).
ROUTE_WORDS = frozenset("""go head move drive travel navigate proceed roll steer turn keep stay
route path way trip journey corridor corridors hall halls hallway hallways passage passages
aisle aisles door doors doorway doorways gate entrance exit lift lifts elevator elevators
stairs staircase stairwell ramp ramps lane lanes side sides left right middle centre center
wall walls floor floors room rooms area areas zone zones speed speeds slow slowly fast faster
pace quickly carefully metre metres meter meters feet foot cm distance clearance margin
robot wheels legs avoid via through past around cross enter exit leave reach arrive stop
wait park follow behind ahead queue yield overtake pass detour shortcut map goal destination
obstacle obstacles corner corners junction intersection crossing shelf shelves rack racks
person people crowd""".split())
#: Modal verbs: a question they start asks for an action ("could the robot ...?").
MODALS = frozenset("can could would will shall may might".split())
#: Inverted starts of a yes/no question.
INVERTED_STARTS = frozenset("is are was were am does did has have had isnt arent doesnt didnt wasnt".split())
#: Question words, and the words after them that make a question of the sentence.
WH_WORDS = frozenset("what whats how why when where who whom whose which".split())
WH_FOLLOWERS = frozenset("""is are was were do does did has have had will would can could should
many much far long old big often time kind sort""".split())
#: Request forms: "could you ...?", "can we ...?" ask for an action, not an answer.
REQUEST_HEADS = (("can", "you"), ("could", "you"), ("would", "you"), ("will", "you"), ("can", "we"),
                 ("could", "we"), ("shall", "we"), ("would", "you", "mind"), ("can", "i", "ask", "you"),
                 ("do", "you", "mind"), ("how", "about"), ("what", "about"), ("why", "not"), ("mind",),
                 ("maybe",), ("perhaps",), ("please",), ("any", "chance"))
#: Request forms anywhere in a question ("would it be possible to ...", "is there any way you
#: could ...", "do you think you could ...").
REQUEST_INSIDE = (("you", "could"), ("you", "can"), ("you", "would"), ("possible", "to"), ("any", "chance"),
                  ("we", "could"), ("we", "can"), ("able", "to"))


#: Clauses that only point back at the instruction ("keep that in mind", "plan accordingly").
META_PHRASES = (("keep", "that", "in", "mind"), ("bear", "that", "in", "mind"), ("with", "that", "in", "mind"),
                ("keep", "this", "in", "mind"), ("bear", "this", "in", "mind"), ("with", "this", "in", "mind"),
                ("plan", "accordingly"), ("act", "accordingly"), ("remember", "that"), ("remember", "this"),
                ("just", "so", "you", "know"), ("for", "your", "information"), ("in", "mind"))


def is_filler(items: Sequence) -> bool:
    """Whether a clause is only pleasantries and filler ("thanks!", "if you can", "please")."""
    words = clause_words(items)
    if has_phrase(words, META_PHRASES):
        rest = [w for w in words if w not in FILLER_WORDS and w not in ("keep", "bear", "with", "in", "mind",
                                                                          "plan", "act", "accordingly",
                                                                          "remember", "know", "information",
                                                                          "choose", "your", "route", "this")]
        return not rest
    return bool(words) and all(w in FILLER_WORDS for w in words)


def is_goal_talk(items: Sequence) -> bool:
    """Whether a clause is route talk that sets nothing ("then head to the goal", "go")."""
    words = clause_words(items)
    return bool(words) and all(w in GOAL_WORDS or w in FILLER_WORDS for w in words) and any(
        w in GOAL_WORDS and w not in FILLER_WORDS for w in words)


def is_question(words: Sequence[str], ends_with_question_mark: bool) -> bool:
    """Whether a sentence (its normalised words) asks a question rather than requests an
    action: it ends with "?" or starts with a question word, and it is not a request form
    ("could you ...", "can we ...", "how about ...")."""
    words = [w for w in words if w not in ("so", "and", "hey", "ok", "okay", "robot", "please", "well", "um")]
    if not words:
        return False
    if any(tuple(words[:len(h)]) == h for h in REQUEST_HEADS):
        return False
    if has_phrase(words, REQUEST_INSIDE):
        return False
    if words[0] in MODALS:  # "can the rover make a dash for the lift?": asks for an action
        return False
    if ends_with_question_mark:
        return True
    # without "?": an inverted start ("is the lab open") or a question word before an auxiliary
    # ("what is ...", "how many ..."); "when you reach a wall, ..." is a condition, not a question
    if words[0] in INVERTED_STARTS:
        return True
    return words[0] in WH_WORDS and len(words) > 1 and words[1] in WH_FOLLOWERS


def route_relevant(items: Sequence) -> bool:
    """Whether a clause names a place or a route word (:data:`ROUTE_WORDS`)."""
    for it in items:
        if it.kind == "place":
            return True
        for w in it.norm.split():
            if w in ROUTE_WORDS or any(s in ROUTE_WORDS for s in stems(w)[1:]):
                return True
    return False
