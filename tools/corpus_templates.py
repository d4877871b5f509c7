"""Slot-filled sentence frames that compose the template part of the extended corpora's
seen split.

A :class:`Frame` is a ``str.format`` pattern whose ``{slots}`` are filled from synonym
lists: a slot is looked up first in the intent's own lists (``INTENT_SLOTS``), then in the
environment's (``ENV_SLOTS``), then in the shared ones (``COMMON_SLOTS``). :func:`generate`
draws frames round-robin and slot values from a seeded ``numpy`` generator, lower-cases
the first letter now and then, adds a typo now and then, and skips sentences that repeat
an earlier one or come too close to a sentence it is told to keep away from (the unseen
split). The generated sentences are written into ``data/<env>_extended.json`` with
``"source": "template"``; the data file is the truth and the tests check that it equals
what :func:`generate` gives for the seed stored in the file.

The unseen split is written by hand and shares no frame with this module:
:func:`matching_frame` finds the frame a sentence fits, and the tests assert that no
unseen sentence fits any.
"""

from __future__ import annotations

import json
import re
import string
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from igprm.envs import INTENTS, check_env, check_intent
from igprm.errors import ParameterError
from igprm.instructions.corpus import Sentence, has_negation_cue, normalise, robot_types, tokens

#: Seed of the template part of the packaged extended corpora.
GENERATOR_SEED = 2024
#: Template sentences per intent in the packaged extended corpora.
TEMPLATES_PER_INTENT: dict[str, int] = {"synthetic": 120, "indoor": 50}
#: Probability that a generated sentence gets one typo / starts lower-case.
TYPO_RATE = 0.07
LOWERCASE_RATE = 0.2


@dataclass(frozen=True)
class Frame:
    """A sentence pattern with ``{slot}`` fields; ``negation`` marks frames whose meaning
    hinges on a negated or avoid-phrase."""

    text: str
    negation: bool = False

    @property
    def slots(self) -> tuple[str, ...]:
        return tuple(f for _, f, _, _ in string.Formatter().parse(self.text) if f)


# ------------------------------------------------------------------ shared slot values
COMMON_SLOTS: dict[str, tuple[str, ...]] = {
    "pol": ("", "", "", "please ", "kindly ", "now ", "ok, ", "okay, ", "hey robot, ",
            "robot, ", "alright, "),
    "q": ("could you", "can you", "would you", "will you", "could you please",
          "can you please", "would you please"),
    "want": ("I want you to", "I'd like you to", "I would like you to", "I need you to",
             "we want you to", "you should", "you need to", "make sure to", "remember to",
             "be sure to", "try to", "it's best to", "you ought to", "it would be great if you could"),
    "end": ("", ".", ".", ".", "!", " please.", ", please.", ", thanks.", ", thank you."),
    "rend": ("", ".", ".", "!", ", keep that in mind.", ", plan accordingly.", ", remember that.",
             ", so choose your route with that in mind."),
    "dont": ("don't", "do not", "never", "please don't", "try not to", "you shouldn't",
             "you must not", "dont", "please do not"),
    "avoid": ("avoid", "stay away from", "keep away from", "keep out of", "steer clear of",
              "skip", "stay out of", "stay clear of", "stay off", "bypass", "ignore"),
    "nevermind": ("never mind", "forget about", "don't worry about", "don't care about",
                  "ignore", "no need to think about", "pay no attention to", "don't bother with",
                  "disregard", "don't fuss over"),
    "dest": ("to the goal", "to the target", "to the destination", "to the end point", "there",
             "to the finish", "to the goal point", "to the target location"),
}

# ------------------------------------------------------------------ synthetic
_NARROW = ("narrow", "narrower", "narrowest", "tight", "tighter", "tightest", "slim",
           "slimmer", "cramped", "skinny", "skinnier", "constricted", "confined", "small",
           "smaller", "smallest", "thin", "thinner", "tiny", "restricted", "snug", "slender",
           "little", "compact", "less wide", "more confined", "less spacious")
_WIDE = ("wide", "wider", "widest", "broad", "broader", "roomy", "roomier", "spacious",
         "open", "generous", "large", "larger", "big", "bigger", "biggest", "ample", "airy",
         "more open", "more spacious", "less cramped", "wide-open", "generously sized")
_NARROW_COMP = ("narrower", "tighter", "slimmer", "smaller", "thinner", "skinnier", "more cramped",
                "more confined")
_WIDE_COMP = ("wider", "broader", "roomier", "bigger", "larger", "more spacious", "more open")
_NARROW_TERSE = ("narrow", "tight", "slim", "thin", "skinny", "small", "narrower", "tighter")
_WIDE_TERSE = ("wide", "broad", "roomy", "spacious", "big", "wider", "wide open")

_NARROW_REASONS = (
    "the hallway is crowded", "there are lots of people around",
    "people are walking in the main corridors", "you should stay out of people's way",
    "you're a robot vacuum sneaking around unnoticed", "we don't want to disturb anyone",
    "the shoppers need the big aisles", "you are small enough to fit anywhere",
    "nobody should notice you", "the open areas are busy",
    "visitors are using the main walkways", "there is an event in the wide hallways",
    "the guests want some privacy", "you should keep a low profile",
    "the wide corridors are reserved for people", "you're on a stealth mission",
    "staff are moving equipment through the big openings",
    "children are playing in the open space", "you must not get in anyone's way",
    "it's rush hour in the building", "the main passages are full of customers",
    "we want you out of sight",
)
_WIDE_REASONS = (
    "you are carrying a wide pallet", "people should see the ads on you",
    "you're transporting a bulky box", "we want customers to notice you",
    "you're towing a big cart", "the load is very wide", "you need plenty of clearance",
    "your sensors are a bit noisy today", "you should stay comfortable",
    "the visitors want to interact with you", "you are a large robot",
    "we want people to see the new display on your screen", "scraping the walls must not happen",
    "you're giving a tour and the group follows you", "you have a wide trailer attached",
    "you're advertising the new menu", "you are greeting guests",
    "safety margins matter today", "your arms stick out to the sides",
    "you're carrying a big banner", "the cargo overhangs your base",
    "we want you to be seen",
)

SYNTHETIC_SLOTS: dict[str, tuple[str, ...]] = {
    "verb": ("take", "use", "choose", "pick", "go through", "prefer", "favour", "favor",
             "stick to", "opt for", "pass through", "aim for", "go for", "prioritise",
             "prioritize", "select", "move through", "travel through", "head through",
             "drive through", "keep to", "route through", "navigate through", "look for",
             "follow"),
    "verb_ing": ("using", "taking", "choosing", "favouring", "preferring", "sticking to",
                 "going through", "passing through", "keeping to"),
    "passage": ("passages", "passage", "gaps", "gap", "openings", "opening", "corridors",
                "corridor", "routes", "route", "paths", "path", "doorways", "lanes",
                "aisles", "channels", "holes in the walls", "breaks in the walls", "crossings",
                "gateways", "spaces", "hallways", "doors", "passageways", "pathways", "alleys"),
    "passages": ("passages", "gaps", "openings", "corridors", "routes", "paths", "doorways",
                 "lanes", "aisles", "channels", "holes in the walls", "crossings", "gateways",
                 "hallways", "doors", "passageways", "pathways", "alleys"),
    "maxmin_obj": ("the width of the passages you use", "the width of the gaps you pass through",
                   "the size of the openings you take", "the passage width", "the gap width",
                   "the width of your route"),
    "tail": ("", "", "", " whenever possible", " if you can", " where possible",
             " when you have a choice", " every time", " at each wall", " on the way to the goal",
             " through every wall", " today", " for this run", " from now on",
             " for the whole trip", " wherever there is a choice", " at every wall"),
    "tail_neg": ("", "", "", " today", " for this run", " at any wall", " on the way to the goal",
                 " from now on", " this time", " at all"),
    "comp": ("over", "instead of", "rather than", "in preference to", "and not"),
    "pref": ("preferred", "please", "only", "are better", "first", "all the way", "if possible",
             "wherever possible", "for this trip", "are the priority"),
    "terse_pre": ("", "", "go ", "keep it ", "think "),
    "verb_neg": ("take", "use", "go through", "pass through", "choose", "pick", "enter", "cross",
                 "head through", "travel through", "drive through", "move through", "route through",
                 "go into"),
    "go_verb": ("go", "get", "head", "move", "drive", "travel", "make your way", "proceed",
                "navigate"),
    # shortest
    "route": ("the shortest route", "the shortest path", "the quickest route", "the fastest way",
              "the most direct path", "the most direct route", "the quickest path",
              "the shortest way", "a direct line", "the straightest path", "the fastest route",
              "the most efficient route", "the shortest possible path",
              "the route with the least distance", "the most efficient path", "the fastest path"),
    "verb_s": ("take", "use", "choose", "follow", "find", "pick", "plan", "give me", "stick to",
               "compute", "go by", "opt for", "aim for", "go for", "select", "head along"),
    "manner": ("as fast as possible", "as quickly as you can", "directly", "without detours",
               "by the shortest route", "in the least time", "efficiently", "fast", "quickly",
               "with no detours", "in a straight line", "asap", "right away",
               "by the most direct path", "as directly as possible"),
    "tail_s": ("", "", " to the goal", " to the target", " please", " this time", " for this run",
               " every time", " from start to goal", " today"),
    "reason_s": ("we are late", "we're running late", "the customer is waiting", "time is short",
                 "the battery is low", "this is urgent", "it's an emergency", "every second counts",
                 "we're behind schedule", "the delivery is overdue", "the meeting starts in a minute",
                 "the shop closes soon", "the order has to arrive now", "you're being timed",
                 "there is a deadline", "the patient needs this right away",
                 "we have lots of jobs queued", "the boss is waiting", "we're in a rush",
                 "the food is getting cold", "the guests are waiting for their drinks",
                 "I'm in a hurry", "I'm in a rush"),
    "width_ref": ("the width", "the width of the passages", "how wide the gaps are", "the gap size",
                  "whether a passage is narrow or wide", "the size of the openings",
                  "narrow or wide", "which gap is bigger", "passage width", "the corridor widths",
                  "how big the openings are"),
    "just": ("just get there", "just take the shortest route", "just go the most direct way",
             "just be quick", "just go straight to the goal", "just hurry",
             "only the distance matters", "only speed matters", "shortest is all that counts",
             "just take the fastest path"),
    "waste": ("on detours", "choosing passages", "looking for wide gaps", "looking for narrow gaps",
              "picking a passage", "going around", "on the long way round",
              "comparing the openings"),
    "minimise": ("minimise", "minimize", "reduce", "cut", "keep down", "cut down"),
    "length_noun": ("the path length", "the travel distance", "the travel time",
                    "the distance travelled", "the length of the route", "the total distance",
                    "the time to the goal", "the distance to the goal"),
    "width_any": ("any gap", "any passage", "either passage", "narrow or wide", "whatever opening",
                  "any width", "wide or narrow", "any opening"),
    "terse_s": ("fast", "shortest", "quickest", "go direct", "direct route", "shortest path",
                "straight there", "quick", "hurry", "asap", "fastest way", "shortest route",
                "fastest", "go fast", "direct", "quick route"),
}

_PASSAGE_FRAMES: tuple[Frame, ...] = (
    Frame("{pol}{verb} the {adj} {passage}{tail}{end}"),
    Frame("{q} {verb} the {adj} {passage}{tail}?"),
    Frame("{want} {verb} the {adj} {passage}{tail}{end}"),
    Frame("{verb} the {adj} {passages} {comp} the {opp_adj} ones{end}"),
    Frame("{reason}, so {verb} the {adj} {passage}{end}"),
    Frame("{verb} the {adj} {passage} because {reason}{end}"),
    Frame("{reason}{rend}"),
    Frame("{adj} {passages} {pref}{end}"),
    Frame("{adj} {passage}{end}"),
    Frame("{terse_pre}{terse}{end}"),
    Frame("the {adj_comp} the better{end}"),
    Frame("{pol}{go_verb} {dest} through the {adj} {passage}{end}"),
    Frame("{pol}{verb_x} the {adj} {passages}{tail}{end}"),
    Frame("{pol}{maxmin} {maxmin_obj}{end}"),
    Frame("{pol}{verb} {passages} that are as {adj_pos} as possible{end}"),
    Frame("go where the {passages} are {adj_pos}{end}"),
    Frame("{pol}{go_verb} {dest}, {verb_ing} the {adj} {passage}{end}"),
    Frame("{dont} {verb_neg} the {opp_adj} {passage}{tail_neg}{end}", negation=True),
    Frame("{avoid} the {opp_adj} {passages}{tail_neg}{end}", negation=True),
    Frame("no {opp_adj} {passages}{end}", negation=True),
    Frame("{avoid} the {opp_adj} {passages} and {verb} the {adj} ones{end}", negation=True),
    Frame("{reason}, so {dont} {verb_neg} the {opp_adj} {passage}{end}", negation=True),
)

_SHORTEST_FRAMES: tuple[Frame, ...] = (
    Frame("{pol}{verb_s} {route}{tail_s}{end}"),
    Frame("{pol}{go_verb} {dest} {manner}{end}"),
    Frame("{q} {verb_s} {route}{tail_s}?"),
    Frame("{want} {go_verb} {dest} {manner}{end}"),
    Frame("{reason_s}, so {verb_s} {route}{end}"),
    Frame("{reason_s}; {go_verb} {dest} {manner}{end}"),
    Frame("{reason_s}{rend}"),
    Frame("{width_any} is fine, {verb_s} {route}{end}"),
    Frame("{pol}{minimise} {length_noun}{tail_s}{end}"),
    Frame("{verb_s} {route} regardless of {width_ref}{end}"),
    Frame("{terse_s}{end}"),
    Frame("{nevermind} {width_ref}, {just}{end}", negation=True),
    Frame("{nevermind} {width_ref} and {verb_s} {route}{end}", negation=True),
    Frame("{dont} take any detours{tail_s}{end}", negation=True),
    Frame("{dont} waste time {waste}{end}", negation=True),
    Frame("no detours, {verb_s} {route}{end}", negation=True),
)

# ------------------------------------------------------------------ indoor
_WHEELED = ("wheeled robot", "AGV", "cart", "rover", "wheelchair", "delivery robot", "trolley",
            "mobile base", "robot on wheels", "wheeled platform", "service cart",
            "differential-drive robot", "wheeled rover", "robot cart", "wheeled bot",
            "robotic wheelchair", "autonomous cart", "wheeled delivery bot", "robot vacuum",
            "wheeled base", "robot with wheels")
_LEGGED = ("legged robot", "quadruped", "robot dog", "four-legged robot", "walking robot",
           "hexapod", "biped", "humanoid", "robot on legs", "legged platform", "quadruped robot",
           "six-legged robot", "two-legged robot", "legged bot", "dog robot", "robotic dog",
           "walker robot", "spider robot", "bipedal robot", "legged walker", "robot with legs",
           "robot on four legs")
_CAREFUL_ADV = ("carefully", "cautiously", "slowly and carefully", "gently", "safely", "with care",
                "at a careful pace", "without taking risks", "smoothly", "steadily", "delicately",
                "with caution", "in a careful way", "slowly", "at a safe pace")
_RAPID_ADV = ("quickly", "fast", "as fast as possible", "rapidly", "at full speed", "in a hurry",
              "right away", "immediately", "urgently", "as quickly as you can", "without delay",
              "at top speed", "swiftly", "asap", "in a rush", "promptly", "by the fastest route")
_CAREFUL_REASONS = ("the load is fragile", "you're carrying a full cup of coffee",
                    "the parcel contains glass", "there's no hurry", "we have plenty of time",
                    "the floor is slippery", "you're carrying hot soup",
                    "the tray is stacked with glasses", "the cargo is delicate",
                    "this is your first day in the building", "the sensors were just repaired",
                    "the eggs must arrive intact", "safety comes first today",
                    "the package is marked fragile")
_RAPID_REASONS = ("the customer is waiting", "we're late", "this is urgent", "it's an emergency",
                  "the package is overdue", "time is short", "the meeting starts now",
                  "every second counts", "the patient needs the medicine now",
                  "the food is getting cold", "we're behind schedule", "the boss is waiting",
                  "the guests are waiting", "the doctor needs the samples now",
                  "the battery is almost empty")

_CAREFUL_PRE = ("carefully", "cautiously", "slowly", "gently", "safely", "steadily", "delicately")
_RAPID_PRE = ("quickly", "rapidly", "swiftly", "hastily", "urgently", "promptly", "speedily")
_CAREFUL_STATE = ("carrying something fragile", "moving a fragile load", "on a careful mission",
                  "carrying a sleeping passenger", "transporting delicate equipment",
                  "supposed to move cautiously", "meant to play it safe today")
_RAPID_STATE = ("in a hurry", "running late", "in a rush", "late for a delivery",
                "on an urgent job", "behind schedule", "needed right now")

INDOOR_SLOTS: dict[str, tuple[str, ...]] = {
    "dest": ("to the destination", "to the goal", "to the target", "to the kitchen",
             "to the meeting room", "to the charging dock", "to the front desk", "to the lobby",
             "to the end of the hall", "to room 12", "to the office", "to the lab", "there",
             "to the bedroom", "to the exit", "to the storage room", "to the reception",
             "to the elevator", "to the living room"),
    "send": ("move", "send", "take", "guide", "bring", "navigate", "get", "direct", "route",
             "lead"),
    "hey": ("", "", "hey ", "ok ", "okay ", "listen, ", "alright "),
    "avoid": ("avoid", "stay away from", "keep away from", "steer clear of", "stay clear of",
              "stay off", "keep off", "go around", "route around", "bypass", "keep clear of"),
    "should": ("should", "must", "has to", "needs to", "ought to", "is supposed to"),
    "can": ("can", "is allowed to", "may", "is free to"),
    "steps_all": ("all steps", "every step", "all the steps", "every step obstacle",
                  "both low and high steps", "any steps, low or high", "all the bumps",
                  "every ledge", "even the small steps", "all the raised obstacles",
                  "all thresholds", "even the low ledges", "every single step",
                  "steps of any height"),
    "steps_none": ("any steps", "any step", "a single step", "any of the steps", "any bumps",
                   "any ledge, low or high", "even the low steps", "steps of any height",
                   "any raised obstacle", "so much as a small bump"),
    "steps_high": ("the high steps", "the tall steps", "the higher steps", "the big steps",
                   "the tall ledges", "the high obstacles", "the large steps",
                   "the taller step obstacles", "the high ledges", "the tallest steps"),
    "low_ok": ("the low ones are fine", "low steps are ok", "you can climb the low ones",
               "small steps are no problem", "stepping over the low ones is fine",
               "the little ones don't matter", "low ledges are okay"),
    "steps_any": ("the steps", "the bumps", "the step obstacles", "the ledges", "the small steps",
                  "the obstacles on the floor", "the raised tiles", "any of the steps",
                  "bumps or steps", "the high and low steps"),
    "rush_neg": ("no need to hurry", "don't rush", "there's no rush", "don't hurry",
                 "no rushing", "speed doesn't matter", "don't go fast", "never rush",
                 "don't be in a hurry"),
    "rapid_neg": ("don't worry about the steps", "ignore the steps", "never mind the bumps",
                  "no need to be careful", "don't bother avoiding the steps",
                  "don't slow down for the steps", "forget about the bumps",
                  "steps don't matter", "don't be careful", "caution isn't needed",
                  "don't waste time going around the steps"),
    "just_rapid": ("just get there fast", "just go", "take the direct route", "go straight there",
                   "speed is what matters", "go the shortest way", "just hurry",
                   "get there as fast as you can"),
}

INTENT_SLOTS: dict[str, dict[str, dict[str, tuple[str, ...]]]] = {
    "synthetic": {
        "narrow": {"adj": _NARROW, "opp_adj": _WIDE, "adj_comp": _NARROW_COMP,
                   "terse": _NARROW_TERSE, "reason": _NARROW_REASONS,
                   "adj_pos": ("narrow", "tight", "slim", "small", "thin", "skinny", "cramped",
                               "confined", "snug"),
                   "verb_x": ("squeeze through", "slip through", "sneak through", "wriggle through",
                              "duck through"),
                   "maxmin": ("minimise", "minimize", "keep down", "reduce")},
        "wide": {"adj": _WIDE, "opp_adj": _NARROW, "adj_comp": _WIDE_COMP,
                 "terse": _WIDE_TERSE, "reason": _WIDE_REASONS,
                 "adj_pos": ("wide", "broad", "roomy", "open", "spacious", "big", "large",
                             "generous", "ample"),
                 "verb_x": ("sail through", "roll through", "pass comfortably through",
                            "move freely through", "stroll through"),
                 "maxmin": ("maximise", "maximize", "increase", "keep up")},
        "shortest": {},
    },
    "indoor": {
        "wheeled_careful": {
            "robot": _WHEELED, "adv": _CAREFUL_ADV, "reason": _CAREFUL_REASONS,
            "move": ("drive", "move", "go", "roll", "head", "navigate", "travel",
                     "proceed"),
            "cross": ("roll over", "drive over", "go over", "bump over", "touch", "cross"),
            "terse": ("careful", "slowly", "gently now", "cautious mode", "safe route please",
                      "take it easy", "easy does it", "careful driving", "take your time"),
            "adv_pre": _CAREFUL_PRE, "state": _CAREFUL_STATE,
        },
        "wheeled_rapid": {
            "robot": _WHEELED, "adv": _RAPID_ADV, "reason": _RAPID_REASONS,
            "move": ("drive", "move", "go", "roll", "head", "navigate", "travel", "zoom", "race",
                     "hurry"),
            "cross": ("roll over", "drive over", "go over", "bump over", "cross"),
            "terse": ("fast", "hurry", "quick", "full speed", "asap", "go go go", "rush",
                      "step on it", "top speed"),
            "adv_pre": _RAPID_PRE, "state": _RAPID_STATE,
        },
        "legged_careful": {
            "robot": _LEGGED, "adv": _CAREFUL_ADV, "reason": _CAREFUL_REASONS,
            "move": ("walk", "move", "go", "head", "navigate", "travel", "step", "proceed"),
            "climb": ("climb", "step onto", "climb over", "walk over", "go up", "scramble over",
                      "jump onto"),
            "terse": ("careful", "walk slowly", "gently now", "cautious mode", "mind your step",
                      "take it easy", "easy does it", "careful steps", "take your time"),
            "adv_pre": _CAREFUL_PRE, "state": _CAREFUL_STATE,
        },
        "legged_rapid": {
            "robot": _LEGGED, "adv": _RAPID_ADV, "reason": _RAPID_REASONS,
            "move": ("walk", "move", "go", "head", "run", "trot", "sprint", "hurry", "race",
                     "gallop"),
            "cross": ("climb", "step over", "climb over", "walk over", "hop over", "stride over"),
            "terse": ("fast", "hurry", "quick", "full speed", "asap", "go go go", "run",
                      "sprint", "top speed"),
            "adv_pre": _RAPID_PRE, "state": _RAPID_STATE,
        },
    },
}

_INDOOR_COMMON: tuple[Frame, ...] = (
    Frame("{pol}{send} the {robot} {dest} {adv}{end}"),
    Frame("{hey}{robot}, {move} {dest} {adv}{end}"),
    Frame("{q} {send} the {robot} {dest} {adv}?"),
    Frame("{want} {send} the {robot} {dest} {adv}{end}"),
    Frame("instruct the {robot} to {move} {dest} {adv}{end}"),
    Frame("{reason}, so {send} the {robot} {dest} {adv}{end}"),
    Frame("the {robot} {should} {move} {dest} {adv}{end}"),
    Frame("{hey}{robot}, {terse}{end}"),
    Frame("{reason}, {robot}{rend}"),
    Frame("{adv_pre} {send} the {robot} {dest}{end}"),
    Frame("{pol}{send} the {robot} {adv_pre} {dest}{end}"),
    Frame("the {robot} is {state}{end}"),
)
_WHEELED_CAREFUL: tuple[Frame, ...] = (
    Frame("{pol}{send} the {robot} {dest} and {avoid} {steps_all}{end}", negation=True),
    Frame("{hey}{robot}, {rush_neg}; {avoid} {steps_all}{end}", negation=True),
    Frame("{dont} let the {robot} {cross} {steps_none}{end}", negation=True),
    Frame("the {robot} {should} {avoid} {steps_all} on the way {dest}{end}", negation=True),
    Frame("{rush_neg}, {robot}{end}", negation=True),
)
_LEGGED_CAREFUL: tuple[Frame, ...] = (
    Frame("{pol}{send} the {robot} {dest} and {avoid} {steps_high}{end}", negation=True),
    Frame("{hey}{robot}, {avoid} {steps_high}, {low_ok}{end}", negation=True),
    Frame("{dont} let the {robot} {climb} {steps_high}{end}", negation=True),
    Frame("the {robot} {should} {avoid} {steps_high} on the way {dest}{end}", negation=True),
    Frame("{rush_neg}, {robot}{end}", negation=True),
    Frame("the {robot} {can} {climb} the low steps but not {steps_high}{end}", negation=True),
)
_RAPID: tuple[Frame, ...] = (
    Frame("{hey}{robot}, {rapid_neg}, {just_rapid}{end}", negation=True),
    Frame("the {robot} {can} {cross} {steps_any}, {just_rapid}{end}"),
    Frame("{nevermind} {steps_any} and {send} the {robot} {dest} {adv}{end}", negation=True),
)

FRAMES: dict[str, dict[str, tuple[Frame, ...]]] = {
    "synthetic": {"narrow": _PASSAGE_FRAMES, "wide": _PASSAGE_FRAMES, "shortest": _SHORTEST_FRAMES},
    "indoor": {
        "wheeled_careful": _INDOOR_COMMON + _WHEELED_CAREFUL,
        "wheeled_rapid": _INDOOR_COMMON + _RAPID,
        "legged_careful": _INDOOR_COMMON + _LEGGED_CAREFUL,
        "legged_rapid": _INDOOR_COMMON + _RAPID,
    },
}
ENV_SLOTS: dict[str, dict[str, tuple[str, ...]]] = {"synthetic": SYNTHETIC_SLOTS, "indoor": INDOOR_SLOTS}


def slot_values(env: str, intent: str, slot: str) -> tuple[str, ...]:
    """The values slot ``slot`` takes for ``intent`` of ``env``."""
    check_intent(env, intent)
    for table in (INTENT_SLOTS[env][intent], ENV_SLOTS[env], COMMON_SLOTS):
        if slot in table:
            return table[slot]
    raise ParameterError(f"slot {slot!r} has no values for intent {intent!r} of {env!r}")


# ------------------------------------------------------------------ generation
_SPACE_BEFORE = re.compile(r"\s+([,.;:!?])")


def _tidy(text: str) -> str:
    text = " ".join(text.split())
    text = _SPACE_BEFORE.sub(r"\1", text)
    return text[:1].upper() + text[1:]


def _typo(text: str, rng: np.random.Generator) -> str:
    """One realistic typo: ``the`` -> ``teh``, or a swapped, dropped or doubled letter in a
    word of four or more letters (never a robot-type word or a negation cue)."""
    words = text.split(" ")
    candidates = [i for i, w in enumerate(words)
                  if len(w) >= 4 and w.isalpha() and not robot_types(w) and not has_negation_cue(w)]
    if " the " in f" {text} " and rng.random() < 0.25:
        i = [j for j, w in enumerate(words) if w == "the"][0]
        words[i] = "teh"
        return " ".join(words)
    if not candidates:
        return text
    i = candidates[int(rng.integers(len(candidates)))]
    w = words[i]
    k = int(rng.integers(1, len(w) - 1))
    kind = int(rng.integers(3))
    if kind == 0:
        w = w[:k] + w[k + 1] + w[k] + w[k + 2:]
    elif kind == 1:
        w = w[:k] + w[k + 1:]
    else:
        w = w[:k] + w[k] + w[k:]
    words[i] = w
    return " ".join(words)


def fill(frame: Frame, env: str, intent: str, rng: np.random.Generator) -> str:
    """One sentence from ``frame``: each slot gets a value drawn from ``rng``; spacing and
    the first letter are tidied (``rng`` decides lower-case starts and typos)."""
    values = {}
    for slot in frame.slots:
        options = slot_values(env, intent, slot)
        values[slot] = options[int(rng.integers(len(options)))]
    text = _tidy(frame.text.format(**values))
    if rng.random() < LOWERCASE_RATE:
        text = text[:1].lower() + text[1:]
    if rng.random() < TYPO_RATE:
        text = _typo(text, rng)
    return text


def generate(env: str, seed: int = GENERATOR_SEED, per_intent: int | None = None,
             exclude: Iterable[str] = (), keep_away: Sequence[str] = (),
             threshold: float = 0.8) -> list[Sentence]:
    """Template sentences of the seen split, ``per_intent`` for each intent of ``env``.

    Frames are used round-robin; a candidate is dropped if its normalised form was already
    produced or is in ``exclude``, or if its word-set Jaccard similarity to any sentence in
    ``keep_away`` exceeds ``threshold``. Same arguments -> the same list.
    """
    check_env(env)
    n = TEMPLATES_PER_INTENT[env] if per_intent is None else int(per_intent)
    if n < 0:
        raise ParameterError(f"per_intent must be >= 0, got {per_intent}")
    if not 0.0 <= threshold <= 1.0:
        raise ParameterError(f"threshold must lie in [0, 1], got {threshold}")
    rng = np.random.default_rng(seed)
    taken = {normalise(t) for t in exclude}
    away = [tokens(t) for t in keep_away]
    out: list[Sentence] = []
    for intent in INTENTS[env]:
        frames = FRAMES[env][intent]
        made, attempts = 0, 0
        while made < n:
            attempts += 1
            if attempts > 200 * max(n, 1):
                raise ParameterError(f"the templates of {intent!r} ran out of new sentences "
                                     f"after {made} of {n}")
            frame = frames[attempts % len(frames)]
            text = fill(frame, env, intent, rng)
            key = normalise(text)
            words = key.split()
            if (key in taken or words.count("please") > 1 or words.count("thanks") + words.count("thank") > 1
                    or _too_close(frozenset(words), away, threshold)):
                continue
            taken.add(key)
            out.append(Sentence(text, intent, "seen", frame.negation))
            made += 1
    return out


def _too_close(words: frozenset[str], away: list[frozenset[str]], threshold: float) -> bool:
    return any(len(words & a) / len(words | a) > threshold for a in away if words | a)


# ------------------------------------------------------------------ frame matching
def _alternation(values: Iterable[str]) -> str:
    alts = sorted({normalise(v) for v in values}, key=len, reverse=True)
    body = "|".join(r"\s+".join(map(re.escape, a.split())) for a in alts if a)
    optional = "" in alts
    return f"(?:{body})" + ("?" if optional else "")


@lru_cache(maxsize=None)
def frame_pattern(frame: Frame, env: str) -> re.Pattern[str]:
    """A regular expression that fully matches the normalised sentences ``frame`` can
    produce for any intent of ``env`` (without typos)."""
    check_env(env)
    parts = []
    for literal, field, _, _ in string.Formatter().parse(frame.text):
        words = normalise(literal).split()
        if words:
            parts.append(r"\s+".join(map(re.escape, words)))
        if field:
            values: set[str] = set()
            for intent in INTENTS[env]:
                try:
                    values.update(slot_values(env, intent, field))
                except ParameterError:
                    continue
            parts.append(_alternation(values))
    return re.compile(r"\s*".join(parts))


def matching_frame(text: str, env: str) -> Frame | None:
    """The first frame of ``env`` whose pattern fully matches ``normalise(text)``, or None."""
    norm = normalise(text)
    for frame in _all_frames(env):
        if frame_pattern(frame, env).fullmatch(norm):
            return frame
    return None


def _all_frames(env: str) -> list[Frame]:
    check_env(env)
    out: list[Frame] = []
    for frames in FRAMES[env].values():
        out.extend(f for f in frames if f not in out)
    return out


def extended_templates(env: str, hand_seen: Iterable[str], unseen: Sequence[str],
                       seed: int = GENERATOR_SEED, per_intent: int | None = None) -> list[Sentence]:
    """The template part of ``data/<env>_extended.json``: :func:`generate` with every
    hand-written seen sentence and every unseen sentence (of all corpora of ``env``)
    excluded, and the unseen ones also kept at a word-set Jaccard distance (<= 0.8)."""
    unseen = list(unseen)
    return generate(env, seed=seed, per_intent=per_intent, exclude=[*hand_seen, *unseen],
                    keep_away=unseen)


def rebuild_extended_file(path: str | Path, env: str, extra_unseen: Sequence[str] | None = None) -> int:
    """Regenerate the template entries of an extended-corpus JSON file in place.

    Keeps every hand-written entry (``"source": "hand"``) and the file's ``"generator"``
    settings, replaces the template entries by :func:`extended_templates` (keeping away
    from the file's unseen sentences and ``extra_unseen``, by default the packaged paper
    corpus's unseen split) and writes the file back. Returns the number of template
    entries. Use it after editing hand-written entries.
    """
    from igprm.instructions.corpus import load_corpus, load_corpus_file

    check_env(env)
    path = Path(path)
    load_corpus_file(path, env)  # validates the file
    data = json.loads(path.read_text(encoding="utf-8"))
    settings = data.get("generator", {})
    seed = int(settings.get("seed", GENERATOR_SEED))
    per_intent = int(settings.get("per_intent", TEMPLATES_PER_INTENT[env]))
    hand = [e for e in data["sentences"] if e.get("source", "hand") == "hand"]
    if extra_unseen is None:
        extra_unseen = [s.text for s in load_corpus(env, "paper").split("unseen")]
    unseen = [e["text"] for e in hand if e["split"] == "unseen"] + list(extra_unseen)
    hand_seen = [e["text"] for e in hand if e["split"] == "seen"]
    made = extended_templates(env, hand_seen, unseen, seed=seed, per_intent=per_intent)
    data["generator"] = {"seed": seed, "per_intent": per_intent}
    data["sentences"] = hand + [template_entry(s) for s in made]
    path.write_text(json.dumps(data, ensure_ascii=False, indent=1) + "\n", encoding="utf-8")
    return len(made)


def template_entry(sentence: Sentence) -> dict[str, object]:
    """The JSON entry of a template sentence, keys in file order."""
    entry: dict[str, object] = {"text": sentence.text, "intent": sentence.intent, "split": sentence.split}
    if sentence.negation:
        entry["negation"] = True
    entry["source"] = "template"
    return entry
