"""The lexicon-and-scope reader: one sentence -> :class:`Reading`.

How a sentence is read (docs/reading.md has the full rules):

1. tokens (contractions expanded, typos corrected against the vocabulary) are grouped into
   items: known place names first, then the longest grammar phrase, then lexicon words;
2. items are cut into clauses at punctuation, at "but", "so", "because", ..., at "and"/"or"
   before a new verb or negation, and at contrasts ("rather than", "instead of", "X over Y"),
   whose clause starts negated;
3. in each clause a negation ("not", "no", "never", "avoid", "stay clear of", ...) flips the
   passage/pace words after it, a post-posed one ("... is off limits") those before it, a
   dismissal ("never mind", "regardless of") drops them; robot names flip only under a
   negation right before them ("no wheels"); steps avoided mean careful, steps crossed,
   allowed or dismissed mean rapid (low steps allowed say nothing); walls kept away from mean
   wide passages, walls hugged narrow ones;
4. each field takes the value with the larger summed evidence weight; two opposite values
   that are both clearly said make the field ambiguous.
"""

from __future__ import annotations

import contextlib
import logging
import math
from contextvars import ContextVar
from dataclasses import dataclass, field as dc_field
from typing import Any, Iterable, Iterator

from igprm.errors import InstructionError
from igprm.instructions.text import check_instruction
from igprm.reading import grammar as g
from igprm.reading.fields import FIELD_VALUES, FIELDS, Zone
from igprm.reading.clauses import Item, clauses_of, has_cue, imperative, items_of
from igprm.reading.coverage import is_filler, is_goal_talk, is_question, route_relevant
from igprm.reading.implied import (CARRIED_WORDS, CLEAR_STATES, GROUND_WORDS, HAZARD_STATES, PRONOUN_SUBJECTS,
                                   TIME_WORDS, has_avoid_cue, is_permission, place_roles as implied_role, state_of,
                                   relational_mentions)
from igprm.reading.lexicon import TYPO_FACTOR, Entry, is_verb, lookup
from igprm.reading.places import MAX_NAME_WORDS, PlaceTable, place_table
from igprm.reading.quantities import scan as scan_quantities
from igprm.reading.scoped import SPEED_NOUNS, ZONE_PREPS, kept_from, scoped
from igprm.reading.tokens import PUNCT, Token, tokenize

logger = logging.getLogger(__name__)

#: The reader's layers: "rules" (lexicon, grammar, implied states and errands, quantities) and
#: "learned" (the clause classifier, :mod:`igprm.reading.clausemodel`); "all" is the product.
LAYERS = ("all", "rules", "learned")
_LAYERS: ContextVar[str] = ContextVar("igprm_reading_layers", default="all")


@contextlib.contextmanager
def reading_layers(layers: str) -> Iterator[None]:
    """Read with one layer alone inside the block (``"rules"`` or ``"learned"``; ``"all"`` is
    the default), to measure what each contributes (``igprm bench reading``)."""
    if layers not in LAYERS:
        raise InstructionError(f"unknown reader layers {layers!r}; expected one of {', '.join(LAYERS)}")
    token = _LAYERS.set(layers)
    try:
        yield
    finally:
        _LAYERS.reset(token)


_OPPOSITE = {"wide": "narrow", "narrow": "wide", "rapid": "careful", "careful": "rapid",
             "wheeled": "legged", "legged": "wheeled"}
#: Evidence weight of a pronoun that stands for an earlier passage ("stay clear of them").
PRONOUN_WEIGHT = 1.2
#: Evidence weight of a step or wall rule.
RULE_WEIGHT = 1.0


@dataclass(frozen=True)
class Reading:
    """What a sentence asks for.

    Attributes:
        text: the sentence (surrounding whitespace removed).
        passage, pace, robot: values of :data:`igprm.reading.fields.FIELD_VALUES` or None
            (not said, or said both ways equally).
        avoid, via: place names (canonical when places were given, else the spans), in the
            order said.
        confidence: field -> [0, 1], how sure the reader is of that field's value (None
            included: 1.0 when nothing was said about it).
        evidence: field -> the words or spans that decided it.
        ambiguous: fields said both ways ("take the narrow gaps, stay in wide corridors").
        unknown_places: place spans said but not among the known places.
        place_spans: the raw spans that name places, in order.
        clearance_m: the margin from obstacles the whole route should keep, in metres, or
            None ("keep a metre from the walls").
        margins: place -> metres to keep from it ("two metres clear of the server room");
            a place with a margin is also in ``avoid``.
        zones: manners scoped to a place or to the whole route (:class:`~igprm.reading.fields.Zone`).
        not_understood: the clauses of the sentence the reader could not read into any field
            (their texts, in order); pleasantries and filler are never listed.
        about_route: whether some clause of the sentence is about the route at all (a
            sentence that is not is refused by the gate, :mod:`igprm.costs.gating`).
        problems: one-line messages about quantities that cannot be used (a negative or vague
            distance, a distance attached to nothing, an absolute speed with no maximum
            given); the gate refuses a sentence with any.
        relative_places: places named by their relation to a known place ("the room next to
            the lab"); also in ``unknown_places``, so they are refused by name.
        off_route: the clauses of ``not_understood`` that are not about the route (a remark
            beside the instruction is noted, not refused).
    """

    text: str
    passage: str | None = None
    pace: str | None = None
    robot: str | None = None
    avoid: tuple[str, ...] = ()
    via: tuple[str, ...] = ()
    confidence: dict[str, float] = dc_field(default_factory=dict)
    evidence: dict[str, list[str]] = dc_field(default_factory=dict)
    ambiguous: tuple[str, ...] = ()
    unknown_places: tuple[str, ...] = ()
    place_spans: tuple[str, ...] = ()
    clearance_m: float | None = None
    margins: dict[str, float] = dc_field(default_factory=dict)
    zones: tuple[Zone, ...] = ()
    not_understood: tuple[str, ...] = ()
    about_route: bool = True
    problems: tuple[str, ...] = ()
    relative_places: tuple[str, ...] = ()
    off_route: tuple[str, ...] = ()

    def fields(self) -> dict[str, str | None]:
        """The categorical fields, ``{"passage", "pace", "robot"}``."""
        return {"passage": self.passage, "pace": self.pace, "robot": self.robot}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: passage, pace, robot, avoid, via, clearance_m, margins, zones,
        confidence, evidence, ambiguous, unknown_places, not_understood."""
        return {"passage": self.passage, "pace": self.pace, "robot": self.robot,
                "avoid": list(self.avoid), "via": list(self.via),
                "clearance_m": self.clearance_m, "margins": dict(self.margins),
                "zones": [z.to_dict() for z in self.zones],
                "confidence": dict(self.confidence),
                "evidence": {k: list(v) for k, v in self.evidence.items()},
                "ambiguous": list(self.ambiguous), "unknown_places": list(self.unknown_places),
                "not_understood": list(self.not_understood)}


@dataclass
class _Vote:
    field: str
    value: str
    weight: float
    span: str
    clause: int


@dataclass
class _PlaceHit:
    kind: str            # "avoid" or "via"
    name: str            # canonical name, or the span when no table
    span: str
    known: bool


class _ClauseReader:
    """Reads one clause into votes and place hits."""

    def __init__(self, text: str, tokens: list[Token], has_steps: bool):
        self.text = text
        self.tokens = tokens
        self.has_steps = has_steps

    def span(self, first: Item, last: Item | None = None) -> str:
        last = last or first
        return self.text[self.tokens[first.start].start:self.tokens[last.end - 1].end]

    def join(self, first: Item, last: Item) -> str:
        """The span from ``first`` to ``last`` when they are close, else both with "…"."""
        if last.start - first.end <= 2:
            return self.span(first, last)
        return f"{self.span(first)} \u2026 {self.span(last)}"

    def is_step(self, item: Item) -> bool:
        return item.norm in g.STEP_WORDS or (
            self.has_steps and item.norm in ("ones", "stuff", "one", "them", "it", "those", "these"))

    def read(self, items: list[Item], negated: bool, index: int, last_passage: str | None
             ) -> tuple[list[_Vote], list[_PlaceHit], list[str], str | None]:
        """(votes, place hits, place spans) of one clause; ``negated``: the clause follows a
        contrast ("rather than ..."); ``last_passage``: the latest passage value of the
        earlier clauses as said, before any negation (what a pronoun may stand for); the
        fourth result is this clause's latest such mention."""
        mentioned: str | None = None
        votes: list[_Vote] = []
        step_votes: list[_Vote] = []
        places: list[_PlaceHit] = []
        spans: list[str] = []
        boost = g.IMPERATIVE_BOOST if imperative(items) else 1.0
        parity = 1 if negated else 0      # forward negations so far
        objparity = 0                     # "around": negates steps, walls, places only
        local = 0                         # "less", "minimise": the next field word only
        negators: list[Item] = []
        last_kind = ""                    # kind of the latest negation ("neg", "avoid", ...)
        dismissed = ignored = traverse = close = False
        scale = 0                         # +1 after "maximise", -1 after "minimise"
        object_scope: tuple[int, int] | None = None  # parities before an avoid cue
        neg_field: str | None = None      # the field the latest negation governs
        ok = any(it.kind == "cue" and it.cue is not None and it.cue.kind == "ok" for it in items)
        post = [k for k, it in enumerate(items) if it.kind == "cue" and it.cue is not None
                and it.cue.kind == "postneg"]
        copular = [k for k, it in enumerate(items) if k > 0 and it.kind == "cue" and it.cue is not None
                   and it.cue.kind == "neg" and items[k - 1].norm in g.COPULAS]
        flip_before = max(post + copular) if post or copular else -1
        dismiss_before = max((k for k, it in enumerate(items) if it.kind == "cue" and it.cue is not None
                              and it.cue.kind == "postdismiss"), default=-1)

        def flipped(k: int, objects: bool = False) -> bool:
            total = parity + (objparity if objects else 0) + (1 if k < flip_before else 0)
            return total % 2 == 1

        def neg_span(k: int) -> str:
            item = items[k]
            if negators and (parity + objparity) % 2 == 1:
                return self.join(negators[-1], item)
            if k < flip_before:
                return self.join(item, items[flip_before])
            return self.span(item)

        for k, item in enumerate(items):
            cue = item.cue
            nxt = items[k + 1: k + 3]
            if item.kind == "cue" and cue is not None:
                if cue.place == "avoid":  # "avoid the lobby quickly": the scope ends with the object
                    object_scope = (parity, objparity)
                if cue.kind in ("neg", "ignore"):
                    neg_field = None
                    parity += 1
                    negators.append(item)
                    last_kind = "avoid" if cue.place else cue.kind
                    ignored = ignored or cue.kind == "ignore"
                    if any(n.norm in g.QUESTION_WORDS for n in nxt):
                        dismissed = True
                elif cue.kind == "objneg":
                    objparity += 1
                    negators.append(item)
                    last_kind = "avoid"
                elif cue.kind == "localneg":
                    local = 1
                    scale = -1
                    negators.append(item)
                elif cue.kind == "more":
                    scale = 1
                elif cue.kind in ("dismiss", "postdismiss"):
                    dismissed = True
                    if cue.field:
                        votes.append(_Vote(cue.field, cue.value or "", cue.weight * boost,
                                           self.span(item), index))
                elif cue.kind == "close":
                    close = True
                if item.norm in g.TRAVERSE_WORDS:
                    traverse = True
                continue
            if item.norm in g.QUESTION_WORDS and parity + objparity > 0:
                dismissed = True
            if item.norm in g.SCALE_UP or item.norm in g.SCALE_DOWN:
                scale = 1 if item.norm in g.SCALE_UP else -1
            if object_scope is not None and k > 0 and items[k - 1].kind in ("word", "place") \
                    and items[k - 1].norm not in g.DETERMINERS and items[k - 1].norm not in g.INDEFINITES \
                    and not items[k - 1].norm.endswith("ing") \
                    and item.kind != "word" and not (item.kind == "field" and item.entry is not None
                                                     and item.entry.field == "passage"):
                parity, objparity = object_scope  # the avoided object is over
                object_scope = None
            if item.norm.split()[0] in g.TRAVERSE_WORDS:
                traverse = True
            if item.kind == "place":
                spans.append(self.span(item))
                kind = self._place_kind(items, k, post)
                if kind is not None:
                    places.append(_PlaceHit(kind, item.place or "", self.span(item), True))
                continue
            if item.kind == "field" and item.entry is not None:
                entry = item.entry
                weight = entry.weight * (TYPO_FACTOR if item.corrected else 1.0) * boost
                also = g.ALSO.get(item.norm)
                if also is not None and also[2] > 0:
                    votes.append(_Vote(also[0], also[1], also[2] * boost, self.span(item), index))
                if entry.field == "robot":
                    votes.append(self._robot(items, k, entry, weight, index))
                    if item.norm in g.CLIMB_WORDS or lookup(item.norm) and lookup(item.norm)[0] in g.CLIMB_WORDS:
                        if not any(self.is_step(it) for it in items):
                            value = "careful" if flipped(k) and not dismissed else "rapid"
                            step_votes.append(_Vote("pace", value, RULE_WEIGHT * boost, neg_span(k), index))
                    continue
                if entry.field == "passage" and any(self.is_step(n) for n in nxt):
                    continue  # a step's size, not a passage width
                if entry.field == "passage" and any(n.norm in g.LENGTH_NOUNS for n in nxt):
                    if entry.value == "narrow":  # "the smallest total length"
                        votes.append(_Vote("pace", "rapid", weight, self.span(item), index))
                    continue
                if item.norm in g.HARM_WORDS:
                    votes.append(_Vote("pace", "careful", weight, self.span(item), index))
                    continue
                if dismissed or k < dismiss_before or (ignored and entry.field == "pace"):
                    local = 0
                    continue
                flip = flipped(k)
                if flip and parity % 2 == 1 and k >= flip_before:
                    # a negation governs the field of its first target only: "don't go too fast
                    # through the narrow corridors" is careful and narrow
                    if neg_field is None:
                        neg_field = entry.field
                    elif neg_field != entry.field:
                        flip = False
                flip = flip != (local == 1)
                local = 0
                if entry.field == "passage":
                    mentioned = entry.value
                value = _OPPOSITE[entry.value] if flip else entry.value
                span = neg_span(k) if flip or local else self.span(item)
                votes.append(_Vote(entry.field, value, weight, span, index))
                continue
            if self.is_step(item):
                prev = [items[j].norm for j in range(max(0, k - 2), k)]
                low = any(p in g.LOW_WORDS or _is_value(p, "passage", "narrow") for p in prev)
                if dismissed or ignored or k < dismiss_before:
                    step_votes.append(_Vote("pace", "rapid", RULE_WEIGHT * boost, self.span(item), index))
                elif flipped(k, objects=True):
                    step_votes.append(_Vote("pace", "careful", RULE_WEIGHT * boost, neg_span(k), index))
                elif (parity + objparity >= 2 or ok or traverse) and not low:
                    step_votes.append(_Vote("pace", "rapid", RULE_WEIGHT * boost, self.span(item), index))
                if item.norm not in g.WALL_WORDS:  # an obstacle is both: a step and a wall
                    continue
            if item.norm in g.WALL_WORDS:
                if flipped(k, objects=True) and last_kind == "avoid" and not dismissed:
                    votes.append(_Vote("passage", "wide", RULE_WEIGHT * boost, neg_span(k), index))
                elif close:  # "hug the walls" narrow, "try not to brush the walls" wide
                    value = "wide" if flipped(k) else "narrow"
                    votes.append(_Vote("passage", value, RULE_WEIGHT * boost, neg_span(k), index))
                continue
            if item.norm in g.WIDTH_NOUNS and scale and not dismissed:
                votes.append(_Vote("passage", "wide" if scale > 0 else "narrow", RULE_WEIGHT * boost,
                                   self.join(negators[-1], item) if negators else self.span(item), index))
                continue
            if item.norm in g.LENGTH_NOUNS and scale < 0:
                votes.append(_Vote("pace", "rapid", RULE_WEIGHT * boost, self.span(item), index))
                continue
            if item.norm in g.PRONOUNS and flipped(k, objects=True) and last_passage and not dismissed \
                    and not any(v.field == "passage" for v in votes):
                votes.append(_Vote("passage", _OPPOSITE[last_passage], PRONOUN_WEIGHT * boost,
                                   neg_span(k), index))
        if not any(v.field == "pace" for v in votes):
            votes += step_votes  # steps speak for the pace only when no pace word does
        for hit in self._place_spans(items, place_cue_list(items), post):
            places.append(hit)
            spans.append(hit.span)
        return votes, places, spans, mentioned

    def listed_places(self, items: list[Item], kind: str) -> list[_PlaceHit]:
        """Places of a clause that only continues a list ("..., then the lab", "and the
        terrace too"): the earlier clause's place cue ``kind`` carries over."""
        words = [it for it in items if it.norm not in g.LIST_WORDS and it.norm not in g.DETERMINERS]
        if not words or any(it.kind not in ("word", "place") for it in words):
            return []
        if all(it.kind == "place" for it in words):
            return [_PlaceHit(kind, it.place or "", self.span(it), True) for it in words]
        if any(it.kind == "place" for it in words) or len(words) > MAX_NAME_WORDS:
            return []
        return self._names(items, 0, len(items), kind)

    def _robot(self, items: list[Item], k: int, entry: Entry, weight: float, index: int) -> _Vote:
        """A robot vote, flipped only by a negation right before it ("no wheels")."""
        j = k - 1
        while j >= 0 and items[j].norm in g.DETERMINERS:
            j -= 1
        direct = j >= 0 and j >= k - 2 and items[j].kind == "cue" and items[j].cue is not None \
            and items[j].cue.kind == "neg" and not items[j].cue.place
        value = _OPPOSITE[entry.value] if direct else entry.value
        span = self.join(items[j], items[k]) if direct else self.span(items[k])
        return _Vote("robot", value, weight, span, index)

    def _place_kind(self, items: list[Item], k: int, post: list[int]) -> str | None:
        """"avoid", "via" or None for a known place at item ``k``: the latest place cue before
        it, or a post-posed avoid cue after it."""
        if any(p > k for p in post):
            return "avoid"
        before = [kind for j, kind in place_cue_list(items) if j < k]
        return before[-1] if before else None

    def _place_spans(self, items: list[Item], cues: list[tuple[int, str]], post: list[int]
                     ) -> list[_PlaceHit]:
        """Unmatched place-like spans governed by a place cue (or before a post-posed one)."""
        out: list[_PlaceHit] = []
        starts = [(k + 1, kind) for k, kind in cues]
        for p in post:
            if p > 0:
                first = 0
                while first < p and (items[first].norm in g.DETERMINERS or items[first].kind == "cue"):
                    first += 1
                if first < p:
                    out += self._names(items, first, p, "avoid")
        for start, kind in starts:
            out += self._names(items, start, len(items), kind)
        return out

    def _names(self, items: list[Item], start: int, stop: int, kind: str) -> list[_PlaceHit]:
        out: list[_PlaceHit] = []
        k = start
        while k < stop:
            while k < stop and (items[k].norm in g.DETERMINERS or items[k].norm in g.LIST_WORDS or items[k].norm == "or"):
                k += 1
            run: list[Item] = []
            while k < stop and items[k].kind == "word" and items[k].norm not in g.NAME_STOP \
                    and items[k].norm not in g.DETERMINERS and len(run) < MAX_NAME_WORDS:
                run.append(items[k])
                k += 1
            if run and k < stop and items[k].kind == "field" and items[k].entry is not None \
                    and items[k].entry.field == "passage":
                run = []  # "the most capacious openings": a route part described, not a place
            if run and k < stop and items[k].norm in ("a", "b", "c", "d") and (
                    k + 1 == stop or items[k + 1].kind != "word"):
                run.append(items[k])  # "zone A": a letter names the place
                k += 1
            named = bool(run) and (run[-1].norm.isdigit() or len(run[-1].norm) == 1)
            gerund = len(run) == 1 and run[0].norm.endswith("ing")  # "avoid going fast"
            if run and start < run[0].start and k - len(run) - 1 >= 0 and items[k - len(run) - 1].kind == "place" \
                    and len(run) == 1 and run[0].norm in _PLACE_SUFFIXES:
                run = []  # "the library area": the known place's own word
            if run and k < stop and items[k].norm in _OBJECT_STARTS:
                run = []  # "and took your time": a verb and its object, not a name
            if run and not gerund and not any(
                    (it.norm in g.STRUCTURE_WORDS and not named) or it.norm in g.COPULAS
                    or it.norm in g.CLAUSE_STARTS or it.norm in g.PRONOUNS for it in run):
                name = self.span(run[0], run[-1])
                out.append(_PlaceHit(kind, name, name, False))
            if k < stop and items[k].norm in ("and", "or") and k + 1 < stop \
                    and items[k + 1].kind in ("word", "place") \
                    and not (items[k + 1].kind == "word" and is_verb(items[k + 1].norm)
                             and items[k + 1].norm not in g.DETERMINERS):
                continue
            if k < stop and items[k].kind == "place":
                k += 1
                continue
            break
        return out


def _is_value(word: str, field: str, value: str) -> bool:
    found = lookup(word)
    return found is not None and (found[1].field, found[1].value) == (field, value)


def place_cue_list(items: list[Item]) -> list[tuple[int, str]]:
    """(item index, "avoid" | "via") of each place cue of a clause, negation applied
    ("near" is a place cue only when negated)."""
    out = []
    parity = plain = 0
    for k, item in enumerate(items):
        cue = item.cue
        if item.kind != "cue" or cue is None:
            continue
        if k > 0 and items[k - 1].norm in ("the", "a", "an", "this", "that", "your", "our", "my") \
                and len(item.norm.split()) == 1:
            continue  # "the spare battery": an adjective, not "spare the lobby"
        if cue.kind in ("neg", "objneg", "ignore"):
            if cue.place:
                out.append((k, "avoid" if parity % 2 == 0 else "via"))
            else:
                plain += 1
            parity += 1
        elif cue.place == "via":
            out.append((k, "via" if parity % 2 == 0 else "avoid"))
        elif cue.place == "near" and plain % 2 == 1:  # "don't go near the kitchen"
            out.append((k, "avoid"))
    return out


def _decide(votes: list[_Vote]) -> tuple[dict[str, str | None], dict[str, float],
                                         dict[str, list[str]], tuple[str, ...]]:
    values: dict[str, str | None] = {}
    confidence: dict[str, float] = {}
    evidence: dict[str, list[str]] = {}
    ambiguous = []
    for f in FIELDS:
        weights = {v: 0.0 for v in FIELD_VALUES[f]}
        clauses: dict[str, set[int]] = {v: set() for v in FIELD_VALUES[f]}
        for vote in votes:
            if vote.field == f:
                weights[vote.value] += vote.weight
                clauses[vote.value].add(vote.clause)
        a, b = FIELD_VALUES[f]
        win, lose = (a, b) if weights[a] >= weights[b] else (b, a)
        if weights[win] == 0:
            values[f], confidence[f] = None, 1.0
            continue
        if weights[lose] >= 0.6 and weights[lose] >= 0.5 * weights[win]:
            ambiguous.append(f)
        if weights[win] == weights[lose]:
            values[f], confidence[f] = None, 0.5
            evidence[f] = [v.span for v in votes if v.field == f]
            continue
        share = weights[win] / (weights[win] + weights[lose])
        strength = 1.0 - math.exp(-2.0 * weights[win])
        values[f] = win
        confidence[f] = round(share * strength, 4)
        evidence[f] = [v.span for v in votes if v.field == f and v.value == win]
    return values, confidence, evidence, tuple(ambiguous)


def read(text: str, places: Any = None, *, max_speed: float | None = None) -> Reading:
    """The :class:`Reading` of one instruction.

    Args:
        text: the instruction (at most :data:`igprm.embed.MAX_INSTRUCTION_CHARS` characters).
        places: None, a sequence of place names, a mapping name -> aliases, or an object
            with ``place_names()`` (a loaded regions file).
        max_speed: the robot's maximum speed in m/s (``--max-speed``), which turns an
            absolute speed said in the sentence ("0.3 m/s") into a percent; without it such a
            speed is a problem the gate refuses.

    Raises:
        InstructionError: empty, whitespace-only, over-long or non-string text, or a bad
            ``places``.
    """
    return _read(check_instruction(text), place_table(places), max_speed)


def read_many(texts: Iterable[str], places: Any = None, *, max_speed: float | None = None) -> list[Reading]:
    """:func:`read` of each text (the place table is built once)."""
    if isinstance(texts, str):
        raise InstructionError("read_many() takes a sequence of instructions, got a single "
                               "string; use read()")
    table = place_table(places)
    return [_read(check_instruction(t), table, max_speed) for t in texts]


def _read(text: str, table: PlaceTable | None, max_speed: float | None = None) -> Reading:
    tokens = tokenize(text)
    found = scan_quantities(text)
    problems: list[str] = [p.message for p in found.problems]
    zones: list[Zone] = []
    margins: dict[str, float] = {}
    clearance: float | None = None
    items = items_of(tokens, table)
    has_steps = any(t.norm in g.STEP_WORDS for t in tokens)
    reader = _ClauseReader(text, tokens, has_steps)
    votes: list[_Vote] = []
    hits: list[_PlaceHit] = []
    spans: list[str] = []
    relative: list[str] = []
    coverage = _Coverage()
    learned_off: set[str] = set()
    question = is_question([t.norm for t in tokens if t.norm not in PUNCT], text.rstrip().endswith("?"))
    last_passage: str | None = None
    last_place: str | None = None
    clauses = clauses_of(items)
    layers = _LAYERS.get()
    via_groups: list[list[_PlaceHit]] = []
    kept: tuple[str, str | None] | None = None  # what the latest clause keeps away from (walls or a place)
    for index, (clause, negated) in enumerate(clauses):
        lo, hi = tokens[clause[0].start].start, tokens[clause[-1].end - 1].end
        said = [q for q in found.quantities if lo <= q.start < hi]
        # the words of a quantity ("half speed", "two metres") are numbers, not field words
        words_only = [it for it in clause if not any(q.start <= tokens[it.start].start < q.end for q in said)
                      and not (it.norm in SPEED_NOUNS and any(x.is_speed for x in said))] if said else clause
        full, clause = clause, words_only or clause  # the rules read the words; spans name the whole clause
        v, h, s, mentioned = reader.read(clause, negated, index, last_passage)
        said_by_cue = bool(h)  # places given a role by a cue ("avoid", "through"), not by a state or errand
        unattached = [p.message for p in found.problems if lo <= p.start < hi]
        for first, k in relational_mentions(clause):
            span = reader.span(clause[first], clause[k])
            relative.append(span)
            s.append(span)
            h = [hit for hit in h if hit.span != reader.span(clause[k])]
        h = [hit for hit in h if not any(hit.span in r for r in relative)]
        if h and is_permission(clause):
            h = [hit for hit in h if hit.kind != "via"]  # "you may cross the lobby": leave, not an errand
        named = {hit.span for hit in h}
        unroled = [it for it in clause if it.kind == "place" and reader.span(it) not in named
                   and not any(reader.span(it) in r for r in relative)]
        role = implied_role(clause) if unroled else None
        if role is None and unroled and clause[0].norm in g.ORDER_STARTS:
            role = "via"  # "before the lab, stop at reception": the lab is a stop, later in time
        if role in ("avoid", "via"):
            h = h + [_PlaceHit(role, it.place or "", reader.span(it), True) for it in unroled]
        elif not h and not unroled and (not v or all(_state_vote(vote) for vote in v)):
            h = _unnamed_places(reader, clause)  # "the atrium is wet" with no such known place
            s = s + [hit.span for hit in h]
            role = h[0].kind if h else None
            if not h and not v and implied_role(clause) == "avoid" and any(it.norm in GROUND_WORDS for it in clause):
                v = [_Vote("pace", "careful", RULE_WEIGHT, reader.span(clause[0], clause[-1]), index)]  # "the floor is wet"
        h = [hit for hit in h if hit.known or not _not_a_place(hit.span)]
        s = [span for span in s if span in {hit.span for hit in h} or not _not_a_place(span)]
        if h and any(hit.kind == "avoid" for hit in h) and state_of(clause) == "ok" and not has_avoid_cue(clause):
            h = [hit for hit in h if hit.kind != "avoid"]  # "the kitchen is no longer off limits"
            role = "ok"
        if role is not None:
            v = [vote for vote in v if not _state_vote(vote)]
        if role == "avoid":  # "broken glass in the corridor": a thing in the place, not a load on board
            strong = 0.7 * (g.IMPERATIVE_BOOST if imperative(clause) else 1.0)
            v = [vote for vote in v if vote.weight >= strong]
        if not h and not v and last_place is not None and role is None and not is_filler(clause):
            h = reader.listed_places(clause, _OPPOSITE_ROLE[last_place] if negated else last_place)
            if table:  # with known places, a list goes on with known places only ("..., code blue!")
                h = [hit for hit in h if hit.known]
            s = [hit.span for hit in h]
        if said or any(vote.field == "pace" for vote in v):
            got = scoped(full, said, _clause_pace(v), {hit.name for hit in h if hit.kind == "avoid"}, max_speed,
                         [tokens[it.start].start for it in full], kept)
            if not got.zones and not any(it.kind == "place" for it in clause):
                unnamed = _zone_spans(reader, clause)  # "slow down in the canteen", no such known place
                if unnamed:
                    h = h + unnamed
                    got.drop_pace = True
            if got.drop_pace:
                v = [vote for vote in v if vote.field != "pace"]
            h = [hit for hit in h if not (hit.kind == "via" and hit.name in got.avoid)]  # "give the lab a 1 m berth"
            h = h + [_PlaceHit("avoid", name, name, True) for name in got.avoid
                     if not any(hit.name == name and hit.kind == "avoid" for hit in h)]
            if zones and zones[-1].place is not None and len(got.zones) == 1 and got.zones[0].place is None \
                    and got.zones[0].pace is None and len(clause) <= 4:
                # "slow down in the dock, 10 % at most": the number is the previous zone's
                zones[-1] = Zone(zones[-1].place, zones[-1].pace, got.zones[0].speed)
                got.zones = []
            zones += got.zones
            margins.update(got.margins)
            clearance = got.clearance_m if got.clearance_m is not None else clearance
            unattached += got.problems
            if got.zones or got.margins or got.clearance_m is not None:
                role = role or "ok"
        kept = kept_from(full, h) or kept
        problems += [m for m in unattached if m not in problems]
        if not v and not h and role is None and _dismisses(clause):
            role = "ok"  # "it doesn't matter how wide the gaps are": read, and it sets nothing
        understood = _read_into(v, h, role, reader.span(clause[0], clause[-1]), relative)
        if layers == "learned":  # the learned layer alone: the rules' reading of the clause is dropped
            v, h, role, understood = [], [], None, False
        if layers != "rules" and not unattached and not is_filler(clause) \
                and not (not understood and is_goal_talk(clause)):
            learned = _learned(text, tokens, full, lo, hi)
            if learned is not None:
                v, h, role, off = _apply_learned(learned, clause, reader, v, h, role, understood, index,
                                                 said_by_cue, layers == "all" and (bool(votes or hits)
                                                                                   or index + 1 < len(clauses)))
                if off:
                    learned_off.add(reader.span(full[0], full[-1]))
        if question:
            v, h, role = [], [], None
        votes += v
        hits += h
        spans += s
        via_groups.append([hit for hit in h if hit.kind == "via"])
        understood = _read_into(v, h, role, reader.span(clause[0], clause[-1]), relative) and not unattached
        span = reader.span(full[0], full[-1])
        coverage.add(span, clause, understood and not question, off=span in learned_off)
        last_passage = mentioned or last_passage
        last_place = h[-1].kind if h else (None if v or has_cue(clause) else last_place)
    values, confidence, evidence, ambiguous = _decide(votes)
    avoid: list[str] = []
    via: list[str] = []
    unknown: list[str] = list(relative)
    place_evidence: dict[str, list[str]] = {"avoid": [], "via": []}
    ordered = [hit for group in _time_order(clauses, via_groups) for hit in group]
    for hit in [h for h in hits if h.kind == "avoid"] + ordered:
        if table is not None and not hit.known:
            if hit.name not in unknown:
                unknown.append(hit.name)
            continue
        target = avoid if hit.kind == "avoid" else via
        if hit.name not in target:
            target.append(hit.name)
            place_evidence[hit.kind].append(hit.span)
    for kind, names in (("avoid", avoid), ("via", via)):
        if names:
            evidence[kind] = place_evidence[kind]
            confidence[kind] = 1.0
    both = set(avoid) & set(via)
    if both:
        ambiguous = (*ambiguous, "places")
    seen_spans: list[str] = []
    for s in spans:
        if s not in seen_spans:
            seen_spans.append(s)
    return Reading(text=text, passage=values["passage"], pace=values["pace"], robot=values["robot"],
                   avoid=tuple(avoid), via=tuple(via), confidence=confidence, evidence=evidence,
                   ambiguous=ambiguous, unknown_places=tuple(unknown), place_spans=tuple(seen_spans),
                   not_understood=tuple(coverage.not_understood), about_route=coverage.about_route and not question,
                   relative_places=tuple(relative), off_route=tuple(coverage.off_route),
                   zones=tuple(zones), margins=margins, clearance_m=clearance, problems=tuple(problems))


_OPPOSITE_ROLE = {"avoid": "via", "via": "avoid"}


def _read_into(votes: list[_Vote], hits: list[_PlaceHit], role: str | None, span: str, relative: list[str]) -> bool:
    """Whether a clause was read into something: a field, a place, a role ("ok" included), or
    a place named by relation (refused by name, so not "not understood")."""
    return bool(votes or hits or role or any(r in span for r in relative))

#: Generic words after a known place that belong to it ("the library area").
_PLACE_SUFFIXES = frozenset("area areas zone region section space part side end wing room bit".split())
#: Words that start a verb's object: a "name" right before one is a verb ("took your time").
_OBJECT_STARTS = frozenset("your my our their his her its the a an this that these those".split())
#: Prepositions before the place of an errand ("from reception", "with security").
_ERRAND_PREPS = frozenset("from at with to in into by".split())


def _zone_spans(reader: _ClauseReader, clause: list[Item]) -> list[_PlaceHit]:
    """Unknown place spans after a zone preposition of a clause with a manner ("slow down in
    the canteen" names "canteen"): refused by name like any unknown place."""
    for k, it in enumerate(clause):
        if it.norm in ZONE_PREPS:
            hits = [h for h in reader._names(clause, k + 1, len(clause), "via") if not _not_a_place(h.span)]
            if hits:
                return hits
    return []


def _modifier_place(hit: _PlaceHit) -> _PlaceHit:
    """"kitchen floor" names the kitchen: a place span ending in a ground word ("floor",
    "floors") stands for the words before it."""
    words = hit.span.split()
    if len(words) > 1 and words[-1].lower() in GROUND_WORDS:
        name = " ".join(words[:-1])
        return _PlaceHit(hit.kind, name, name, hit.known)
    return hit


def _not_a_place(span: str) -> bool:
    """Whether a span's head noun is the route's own surface or a thing carried ("the floor",
    "the tray"): a state of it is not a place to avoid."""
    words = span.lower().split()
    if not words:
        return True
    if len(words) == 1 and (words[0].endswith("ly") or words[0] in _NOT_NAMES
                            or (is_verb(words[0]) and words[0] not in _ROOM_NOUNS)):
        return True  # "see", "interact", "comfortably", "where": not the name of a place
    return (words[-1] in GROUND_WORDS or words[-1] in CARRIED_WORDS or words[0] in PRONOUN_SUBJECTS
            or words[-1] in _GOAL_NOUNS or any(w in TIME_WORDS for w in words))


#: Words that never name a place on their own.
_NOT_NAMES = frozenset("""where everyone everybody someone somebody anyone anybody nobody both even
all each either neither whichever wherever here there""".split())
#: The goal of the route is not a named place ("head to the finish").
_GOAL_NOUNS = frozenset("goal goals destination target finish end endpoint".split())


#: Verb-looking words that are also common nouns of a room or area ("store", "park").
_ROOM_NOUNS = frozenset("""store stores office park dock bay hall lab kitchen lounge lobby ward gym
library pantry garage shop study den cell storage""".split())


def _unnamed_places(reader: _ClauseReader, clause: list[Item]) -> list[_PlaceHit]:
    """Place spans of a state or errand clause that names no known place: the subject of a
    hazard state ("the atrium floor is wet" -> "atrium floor"), the place of an event ("a
    meeting in the boardroom") or of an errand ("collect the parcel from reception"). They
    are unknown places, refused by name, never guessed."""
    role = implied_role(clause)
    if role not in ("avoid", "via"):
        return []
    words = [it.norm for it in clause]
    if role == "avoid":
        for k, w in enumerate(words):
            if w in g.COPULAS:
                hits = [_modifier_place(h) for h in reader._names(clause, 0, k, "avoid")
                        if h.span.split()[0].lower() not in ("there", "it")]
                hits = [h for h in hits if not _not_a_place(h.span)]
                if hits:
                    return hits
                break
    starts = [k + 1 for k, w in enumerate(words) if w in _ERRAND_PREPS]
    for start in reversed(starts):
        hits = [h for h in reader._names(clause, start, len(clause), role) if not _not_a_place(h.span)]
        if hits:
            return hits
    return []


#: The learned layer's guess is used only at least this sure (calibrated probability).
LEARNED_MIN = 0.6
#: ... at least this sure in a sentence whose other clauses the rules read (a clause beside them
#: is more often a reason than a command: "stay in the open, people need to see you").
LEARNED_BESIDE = 0.9
#: ... and overrides words the lexicon read in a sentence with no instruction only this sure.
LEARNED_VETO = 0.9
_LABEL_FIELDS = {"wide": ("passage", "wide"), "narrow": ("passage", "narrow"), "careful": ("pace", "careful"),
                 "rapid": ("pace", "rapid"), "wheeled": ("robot", "wheeled"), "legged": ("robot", "legged")}


def _learned(text: str, tokens: list[Token], clause: list[Item], lo: int, hi: int) -> Any:
    """The learned layer's :class:`~igprm.reading.clausemodel.ClauseGuess` of a clause (its
    text lower-cased, known places as ``PLACE``), or None when the model cannot be loaded."""
    from igprm.errors import ModelError
    from igprm.reading import clausemodel

    parts, at = [], lo
    for it in clause:
        if it.kind == "place":
            a, b = tokens[it.start].start, tokens[it.end - 1].end
            parts += [text[at:a], " PLACE "]
            at = b
    parts.append(text[at:hi])
    clause_text = " ".join("".join(parts).split())
    try:
        return clausemodel.guess(_lower_keep(clause_text))
    except ModelError as exc:  # a broken install: the rules alone, said once
        if not _LEARNED_WARNED:
            logger.warning("the reader's learned layer is unavailable (%s); reading by rules alone", exc)
            _LEARNED_WARNED.append(True)
        return None


_LEARNED_WARNED: list[bool] = []


def _lower_keep(clause_text: str) -> str:
    """Lower case, except the ``PLACE`` placeholder."""
    return " ".join(w if w == "PLACE" else w.lower() for w in clause_text.split())


def _apply_learned(guess: Any, clause: list[Item], reader: _ClauseReader, v: list[_Vote], h: list[_PlaceHit],
                   role: str | None, understood: bool, index: int, said_by_cue: bool, read_beside: bool
                   ) -> tuple[list[_Vote], list[_PlaceHit], str | None, bool]:
    """(votes, hits, role, off the route) of a clause after the learned layer's guess: it
    reads a clause the rules left unread, and vetoes what the rules read in a clause that
    is not an instruction and that it is sure is not about the route: field words ("fast
    food is unhealthy") or a place's implied state ("the lobby was painted last year");
    never a place given a role by a cue (``said_by_cue``). ``read_beside``: whether the
    rules read another clause of the sentence."""
    label, prob = guess.label, guess.prob
    places = [it for it in clause if it.kind == "place"]
    if understood:
        if label == "offtopic" and prob >= LEARNED_VETO and not said_by_cue and not imperative(clause):
            return [], [], None, True
        return v, h, role, False
    if prob < LEARNED_MIN:
        return v, h, role, False
    if read_beside and prob < LEARNED_BESIDE:
        # beside clauses the rules read, a clause the layer takes for a manner, a place's state
        # or goal talk is a reason given for the instruction ("sprint, the courier is leaving"):
        # understood, and it sets nothing; only a constraint it cannot honour is refused
        if label in _LABEL_FIELDS or label in ("goal", "place_ok", "filler", "avoid_place", "via_place"):
            return v, h, "ok", False
        return v, h, role, label == "offtopic"
    span = reader.span(clause[0], clause[-1])
    if label in _LABEL_FIELDS:
        field_, value = _LABEL_FIELDS[label]
        return [_Vote(field_, value, RULE_WEIGHT * prob, span, index)], h, role, False
    if label in ("avoid_place", "via_place") and places:
        kind = "avoid" if label == "avoid_place" else "via"
        return v, [_PlaceHit(kind, it.place or "", reader.span(it), True) for it in places], kind, False
    if label == "place_ok" and places:
        return v, h, "ok", False
    if label == "goal":
        return v, h, "ok", False
    return v, h, role, label == "offtopic"


def _dismisses(clause: list[Item]) -> bool:
    """Whether a clause says something does not matter or is fine ("never mind the gaps",
    "the small ones are fine"): a dismissal, ignore or leave cue of the grammar."""
    return any(it.kind == "cue" and it.cue is not None and it.cue.kind in ("dismiss", "postdismiss", "ignore", "ok")
               for it in clause)


def _clause_pace(votes: list[_Vote]) -> str | None:
    """The pace a clause's own votes say (the heavier side), or None."""
    weights = {"careful": 0.0, "rapid": 0.0}
    for vote in votes:
        if vote.field == "pace":
            weights[vote.value] += vote.weight
    if not any(weights.values()):
        return None
    return max(weights, key=weights.__getitem__)


def _state_vote(vote: _Vote) -> bool:
    """Whether a vote came from a word that describes a place's state ("open" is a place
    open again, not a wide passage, in "the lab is open again")."""
    words = vote.span.lower().split()
    return bool(words) and all(w in CLEAR_STATES or w in HAZARD_STATES or w in _TEMPORAL for w in words)


#: Words of when a state holds ("the atrium is being mopped right now"): no urgency of the route.
_TEMPORAL = frozenset("now right currently presently still today again yet already at the moment".split())


def _time_order(clauses: list[tuple[list[Item], bool]], groups: list[list[_PlaceHit]]) -> list[list[_PlaceHit]]:
    """The via groups of the clauses in the order of time: a clause starting with "after" or
    "once" happened before the clause it follows ("go to the lobby after collecting the keys
    at reception": reception first); one starting with "before" at the head of the sentence
    happens after the next clause ("before the lab, stop at reception")."""
    order = list(range(len(groups)))
    for c, (clause, _) in enumerate(clauses):
        head = clause[0].norm.split()[0] if clause else ""
        pos = order.index(c)
        if head in ("after", "once") and pos > 0 and groups[c]:
            order.insert(pos - 1, order.pop(pos))
        elif head == "before" and pos + 1 < len(order) and groups[c]:
            order.insert(pos + 1, order.pop(pos))
    return [groups[c] for c in order]


class _Coverage:
    """Which clauses were understood, and whether the sentence is about the route."""

    def __init__(self) -> None:
        self.not_understood: list[str] = []
        self.off_route: list[str] = []
        self.about_route = False

    def add(self, text: str, clause: list[Item], understood: bool, off: bool = False) -> None:
        """Count one clause: ``off`` when the learned layer judged it not about the route."""
        if understood:
            self.about_route = True
        elif is_filler(clause):
            return
        elif is_goal_talk(clause):
            self.about_route = True
        else:
            self.not_understood.append(text)
            if not off and route_relevant(clause):
                self.about_route = True
            else:
                self.off_route.append(text)
