"""Quantities said in an instruction: distances, speed percents and absolute speeds (issue 23).

``find_quantities(text)`` finds every quantity in a sentence and returns them in text order
as :class:`Quantity` (kind, value, character span); nonsense raises :class:`QuantityError`
naming the span. ``scan(text)`` returns the quantities and the problems without raising, for
a reader that reports problems as not understood. Attaching a quantity to the walls, a place
or a zone is the reader's job; this module only reads the numbers. Standard library only;
about 20-60 microseconds per sentence warm.

```python
from igprm.reading.quantities import find_quantities, to_percent
[(q.kind, q.value, q.text) for q in find_quantities("keep a metre and a half from the walls")]
# [('distance', 1.5, 'a metre and a half')]
q, = find_quantities("no faster than 0.3 m/s")      # speed_abs, 0.3 (m/s)
to_percent(q, max_speed=0.6)                          # 50.0 (percent of the maximum)
find_quantities("keep -3 m from the walls")           # QuantityError: "-3 m": a negative amount; ...
```

Kinds and units of :attr:`Quantity.value`:

* ``"distance"``: metres. Units m, metre(s), meter(s), cm, centimetre(s), mm, km, ft, foot,
  feet, ``'``, inch(es), ``in.`` (``in`` alone only before "from", "away", "off", ... or at the
  end), yd, yard(s), mile(s). 1 ft = 0.3048 m, 1 in = 0.0254 m, 1 yd = 0.9144 m.
* ``"speed_percent"``: percent of the robot's maximum speed: "30 %", "30%", "30 percent",
  "30 per cent", "30 pct".
* ``"speed_fraction"``: percent too, said as a fraction of the speed: "half speed",
  "quarter speed", "a third of full speed", "two thirds of max speed", "half the speed",
  "half as fast".
* ``"speed_abs"``: metres per second: a distance unit per second, minute or hour ("0.3 m/s",
  "0.3 metres per second", "30 cm/s", "1 km/h", "1 kph", "2 mph", "1 mile an hour").
  :func:`to_percent` turns it into a percent with the robot's maximum (``--max-speed``).

Numbers: digits ("1.5", ".5", "1,5" with a decimal comma when one or two digits follow the
comma, "1,000" with thousands separators), words from zero to ninety-nine, hyphenated or not,
with hundred / thousand / million / billion ("a million", "one hundred and fifty"), "zero
point five", "a"/"an" before a unit ("a metre", "an inch"), "half a metre", "a quarter of a
metre", "three quarters of a metre", "one and a half metres", "2 and a half m", "a metre and a
half", "a good metre" (= 1 m). Hedges before a number ("about", "at least", "no closer than")
are not part of the quantity; the stated number is read as said.

Refused (:class:`Problem`, one line naming the span), bounds as module constants:

* negative amounts ("-3 m", "minus three metres", "negative 20 percent");
* zero ("0 m", "zero metres", "0 %");
* distances outside [:data:`MIN_DISTANCE_M`, :data:`MAX_DISTANCE_M`] metres, percents outside
  (0, :data:`MAX_PERCENT`], absolute speeds above :data:`MAX_SPEED_MS` m/s;
  :data:`MAX_CLEARANCE_M` bounds the route's clearance and is applied by the reader, which
  knows what a distance is attached to;
* vague amounts with a unit ("a couple of metres", "a few feet", "several metres"): not a
  number, so the sentence is refused rather than guessed;
* ranges ("2-3 m", "two to three metres", "2 or 3 m", "between 1 and 2 m"): say one number;
* a number with no unit where a distance or speed is clearly meant: before "from", "away",
  "off", "clear", "back", "clearance", "berth", "margin" ("keep 2 from the walls"), or after
  "distance of", "clearance of", "margin of", "speed of", ... ("at a speed of 50"). "One" is
  never read as a bare number (it is usually a pronoun: "the wide one from the lab").
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from igprm.errors import InstructionError

#: Smallest distance read, in metres (below any map's resolution: "2 mm" is refused).
MIN_DISTANCE_M: float = 0.01
#: Largest distance read, in metres (a margin around a place; "a million metres" is refused).
MAX_DISTANCE_M: float = 50.0
#: Largest clearance from walls and obstacles for the whole route, in metres (reader's bound).
MAX_CLEARANCE_M: float = 10.0
#: Largest speed percent (of the robot's maximum).
MAX_PERCENT: float = 100.0
#: Largest absolute speed read, in m/s.
MAX_SPEED_MS: float = 10.0

KINDS: tuple[str, ...] = ("distance", "speed_percent", "speed_abs", "speed_fraction")
SPEED_KINDS: tuple[str, ...] = ("speed_percent", "speed_abs", "speed_fraction")


class QuantityError(InstructionError):
    """A quantity in an instruction is nonsense (negative, zero, out of bounds, vague, a
    range, or without a unit). ``problems`` holds every :class:`Problem` found."""

    def __init__(self, message: str, problems: tuple["Problem", ...] = ()) -> None:
        super().__init__(message)
        self.problems = problems


@dataclass(frozen=True)
class Quantity:
    """A quantity said in a sentence.

    Attributes:
        kind: "distance" | "speed_percent" | "speed_abs" | "speed_fraction".
        value: metres (distance), percent of the maximum speed (speed_percent,
            speed_fraction) or metres per second (speed_abs).
        start, end: character span in the text (``text[start:end] == self.text``).
        text: the span.
    """

    kind: str
    value: float
    start: int
    end: int
    text: str

    @property
    def is_speed(self) -> bool:
        """True for the three speed kinds."""
        return self.kind in SPEED_KINDS


@dataclass(frozen=True)
class Problem:
    """A quantity that cannot be used: ``message`` is one line naming the span."""

    start: int
    end: int
    text: str
    message: str


@dataclass(frozen=True)
class Scan:
    """Everything :func:`scan` found: usable quantities and problems, each in text order."""

    quantities: tuple[Quantity, ...]
    problems: tuple[Problem, ...]


# ---------------------------------------------------------------- vocabulary
_UNITS = {w: i for i, w in enumerate(
    "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen "
    "fifteen sixteen seventeen eighteen nineteen".split())}
_TENS = {w: 10 * (i + 2) for i, w in enumerate(
    "twenty thirty forty fifty sixty seventy eighty ninety".split())}
_SCALES = {"hundred": 100.0, "thousand": 1e3, "million": 1e6, "billion": 1e9}
_ARTICLES = {"a", "an"}
#: Fraction words -> value; plural forms for "two thirds", "three quarters".
_FRACTIONS = {"half": 0.5, "halves": 0.5, "third": 1 / 3, "thirds": 1 / 3, "quarter": 0.25,
              "quarters": 0.25, "fourth": 0.25, "fourths": 0.25}
_NUMERATORS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3}
#: Distance units -> metres. Full words may follow "a"/"an" ("a metre").
_UNIT_WORDS = {
    "metre": 1.0, "metres": 1.0, "meter": 1.0, "meters": 1.0,
    "centimetre": 0.01, "centimetres": 0.01, "centimeter": 0.01, "centimeters": 0.01,
    "millimetre": 0.001, "millimetres": 0.001, "millimeter": 0.001, "millimeters": 0.001,
    "kilometre": 1000.0, "kilometres": 1000.0, "kilometer": 1000.0, "kilometers": 1000.0,
    "foot": 0.3048, "feet": 0.3048, "inch": 0.0254, "inches": 0.0254,
    "yard": 0.9144, "yards": 0.9144, "mile": 1609.344, "miles": 1609.344,
}
_UNIT_ABBR = {"m": 1.0, "cm": 0.01, "mm": 0.001, "km": 1000.0, "ft": 0.3048, "yd": 0.9144,
              "yds": 0.9144, "mi": 1609.344}
#: Marks that are units only when glued to the number ("3'", "6\"").
_UNIT_MARKS = {"'": 0.3048, "\u2032": 0.3048, '"': 0.0254, "\u2033": 0.0254}
_INCH = 0.0254
#: Glued speed units -> m/s.
_SPEED_WORDS = {"kph": 1000 / 3600, "kmh": 1000 / 3600, "kmph": 1000 / 3600,
                "mph": 1609.344 / 3600, "mps": 1.0}
#: Time units -> seconds (for "per second", "/h", "an hour").
_TIMES = {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0,
          "min": 60.0, "mins": 60.0, "minute": 60.0, "minutes": 60.0,
          "h": 3600.0, "hr": 3600.0, "hrs": 3600.0, "hour": 3600.0, "hours": 3600.0}
_PER = {"per", "a", "an", "each", "every"}
_PERCENT_WORDS = {"percent", "pct", "percentage"}
_SPEED_NOUNS = {"speed", "pace", "velocity"}
_SPEED_ADJ = {"full", "max", "maximum", "top", "normal", "usual", "regular", "nominal", "rated"}
_DETERMINERS = {"the", "your", "its", "my", "our", "their"}
_VAGUE = {"couple", "few", "several", "some", "many", "multiple", "various", "numerous"}
#: Words after a bare number that say a distance was meant ("keep 2 from the walls").
_DISTANCE_NEXT = {"from", "away", "off", "clear", "back", "clearance", "berth", "margin", "buffer"}
#: Nouns before "of"/"at"/"to"/"is" + a bare number that say a quantity was meant.
_QUANTITY_NOUNS = {"distance", "clearance", "margin", "berth", "buffer", "gap", "speed", "pace",
                   "velocity", "limit"}
_QUANTITY_LINKS = {"of", "at", "to", "is", "=", ":"}
#: Nouns before a bare number that make it a name, not an amount ("room 2 from the lab").
_LABEL_NOUNS = {"room", "rooms", "floor", "level", "bay", "door", "gate", "dock", "aisle", "zone",
                "hall", "station", "wing", "building", "block", "number", "no", "#", "lift",
                "elevator", "corridor", "desk", "shelf", "rack", "platform", "area", "section",
                "office", "lab", "bed", "cell", "unit", "table", "row", "column", "pillar", "robot"}
#: Vulgar fraction characters ("1½ m").
_VULGAR = {"\u00bd": 0.5, "\u00bc": 0.25, "\u00be": 0.75, "\u2153": 1 / 3, "\u2154": 2 / 3}
#: Words after "in" that make it the inch ("6 in from the walls").
_INCH_NEXT = _DISTANCE_NEXT | {"of", "between", "to", "gap", "."}
_NEGATORS = {"minus", "negative"}
_MINUS = {"-", "\u2212"}
_RANGE_WORDS = {"to", "or", "-", "\u2013", "\u2014"}

#: Words a quantity (or a refused amount) can start with; other tokens are skipped at once.
_STARTERS = frozenset(_UNITS) | frozenset(_TENS) | _ARTICLES | frozenset(_FRACTIONS) \
    | frozenset(_NUMERATORS) | _NEGATORS | _MINUS | _VAGUE | frozenset(_VULGAR)
_TOKEN = re.compile(r"\d+(?:[.,]\d+)*|\.\d+|[A-Za-z]+|%|\S")
_THOUSANDS = re.compile(r"\d{1,3}(?:,\d{3})+(?:\.\d+)?")
_DECIMAL_COMMA = re.compile(r"\d+,\d{1,2}")
_PLAIN = re.compile(r"\d+(?:\.\d+)?|\.\d+")


class _Tokens:
    """Lower-cased tokens of a text with their character spans."""

    __slots__ = ("words", "starts", "ends", "n")

    def __init__(self, text: str) -> None:
        self.words: list[str] = []
        self.starts: list[int] = []
        self.ends: list[int] = []
        for m in _TOKEN.finditer(text):
            self.words.append(m.group().lower())
            self.starts.append(m.start())
            self.ends.append(m.end())
        self.n = len(self.words)

    def get(self, i: int) -> str:
        return self.words[i] if 0 <= i < self.n else ""

    def glued(self, i: int) -> bool:
        """Whether token i touches token i - 1 (no space between)."""
        return 0 < i < self.n and self.starts[i] == self.ends[i - 1]


def _digits_value(word: str) -> float | None:
    if _THOUSANDS.fullmatch(word):
        return float(word.replace(",", ""))
    if _DECIMAL_COMMA.fullmatch(word):
        return float(word.replace(",", "."))
    if _PLAIN.fullmatch(word):
        return float(word)
    return None


def _is_digits(word: str) -> bool:
    return bool(word) and (word[0].isdigit() or (word[0] == "." and len(word) > 1))


def _cardinal(t: _Tokens, i: int) -> tuple[float, int] | None:
    """A number in digits or words at token i: (value, index after it), or None."""
    w = t.get(i)
    if w in _VULGAR:
        return _VULGAR[w], i + 1
    if _is_digits(w):
        v = _digits_value(w)
        if v is None:
            return None
        j = i + 1
        # "1/2", "3/4": a fraction in digits
        if t.get(j) == "/" and t.glued(j) and t.get(j + 1).isdigit() and t.glued(j + 1) \
                and w.isdigit() and float(t.get(j + 1)) > 0:
            return v / float(t.get(j + 1)), j + 2
        if w.isdigit():
            # "1½", "1 1/2"
            if t.get(j) in _VULGAR and t.glued(j):
                return v + _VULGAR[t.get(j)], j + 1
            if t.get(j).isdigit() and not t.glued(j) and t.get(j + 1) == "/" and t.glued(j + 1) \
                    and t.get(j + 2).isdigit() and t.glued(j + 2) \
                    and 0 < float(t.get(j)) < float(t.get(j + 2)):
                return v + float(t.get(j)) / float(t.get(j + 2)), j + 3
        return v, j
    total, current, j, said = 0.0, 0.0, i, False
    while j < t.n:
        w = t.words[j]
        if w in _UNITS:
            current += _UNITS[w]
            j += 1
        elif w in _TENS:
            current += _TENS[w]
            j += 1
            k = j + 1 if t.get(j) == "-" and t.glued(j) else j
            if t.get(k) in _UNITS and 0 < _UNITS[t.get(k)] < 10:
                current += _UNITS[t.get(k)]
                j = k + 1
        elif w in _SCALES and said:
            current = max(current, 1.0) * _SCALES[w]
            j += 1
            if _SCALES[w] >= 1e3:
                total, current = total + current, 0.0
            if t.get(j) == "and" and (t.get(j + 1) in _UNITS or t.get(j + 1) in _TENS):
                j += 1
            said = True
            continue
        elif w in _ARTICLES and j == i and t.get(j + 1) in _SCALES:
            current, j = 1.0, j + 1
            said = True
            continue
        else:
            break
        said = True
        if t.get(j) in _SCALES:
            continue
        break
    if not said:
        return None
    value = total + current
    if t.get(j) == "point" and t.get(j + 1) in _UNITS and _UNITS[t.get(j + 1)] < 10:
        digits, k = "", j + 1
        while t.get(k) in _UNITS and _UNITS[t.get(k)] < 10:
            digits += str(_UNITS[t.get(k)])
            k += 1
        value, j = float(f"{int(value)}.{digits}"), k
    return value, j


def _distance_unit(t: _Tokens, i: int, full_words_only: bool = False) -> tuple[float, int] | None:
    """A distance unit at token i (after an optional glued hyphen): (metres, index after)."""
    j = i + 1 if t.get(i) == "-" and t.glued(i) else i
    w = t.get(j)
    if w in _UNIT_WORDS:
        return _UNIT_WORDS[w], j + 1
    if full_words_only:
        return None
    if w in _UNIT_ABBR:
        return _UNIT_ABBR[w], j + 1
    if w in _UNIT_MARKS and t.glued(j):
        return _UNIT_MARKS[w], j + 1
    if w == "in" and (t.get(j + 1) in _INCH_NEXT or j + 1 >= t.n or t.get(j + 1) in {",", ";", "!"}):
        return _INCH, j + 1 + (t.get(j + 1) == ".")
    return None


def _per_time(t: _Tokens, j: int) -> tuple[float, int] | None:
    """"/s", "per second", "an hour", ... at token j: (seconds, index after), or None."""
    w = t.get(j)
    if w == "/" and t.get(j + 1) in _TIMES:
        return _TIMES[t.get(j + 1)], j + 2
    if w in _PER and t.get(j + 1) in _TIMES and len(t.get(j + 1)) > 1:
        return _TIMES[t.get(j + 1)], j + 2
    return None


class _Scanner:
    """One left-to-right pass over the tokens: at each token, a vague amount, a fraction of
    the speed, or a number with its unit (or a bare number that needed one)."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.t = _Tokens(text)
        self.quantities: list[Quantity] = []
        self.problems: list[Problem] = []

    def span(self, i: int, j: int) -> tuple[int, int, str]:
        start, end = self.t.starts[i], self.t.ends[j - 1]
        return start, end, self.text[start:end]

    def problem(self, i: int, j: int, message: str) -> None:
        start, end, s = self.span(i, j)
        self.problems.append(Problem(start, end, s, f'"{s}": {message}'))

    def run(self) -> Scan:
        t, i = self.t, 0
        while i < t.n:
            i = self.at(i)
        return Scan(tuple(self.quantities), tuple(self.problems))

    # one position: returns the next index to look at
    def at(self, i: int) -> int:
        w = self.t.words[i]
        if w not in _STARTERS and not w[0].isdigit() and not (w[0] == "." and len(w) > 1):
            return i + 1
        for attempt in (self.vague, self.fraction_speed, self.amount):
            j = attempt(i)
            if j is not None:
                return j
        return i + 1

    def vague(self, i: int) -> int | None:
        t, j = self.t, i
        if t.get(j) in _ARTICLES:
            j += 1
        if t.get(j) not in _VAGUE:
            return None
        j += 1
        if t.get(j) == "of":
            j += 1
        if t.get(j) == "more":
            j += 1
        unit = _distance_unit(t, j)
        if unit is None:
            if t.get(j) in _PERCENT_WORDS or t.get(j) == "%":
                unit = (0.0, j + 1)
            else:
                return None
        end = unit[1]
        self.problem(i, end, "a vague amount, not a number; say how much (\"2 m\", \"half a metre\")")
        return end

    def fraction_speed(self, i: int) -> int | None:
        """"half speed", "a third of full speed", "two thirds of max speed", "half as fast"."""
        t, j, num = self.t, i, 1
        if t.get(j) in _NUMERATORS and t.get(j + 1) in _FRACTIONS:
            num, j = _NUMERATORS[t.get(j)], j + 1
        w = t.get(j)
        if w not in _FRACTIONS or (num > 1 and not w.endswith("s") and w != "half"):
            return None
        frac = num * _FRACTIONS[w]
        j += 1
        if t.get(j) == "-" and t.glued(j):
            j += 1
        if t.get(j) == "as" and t.get(j + 1) in {"fast", "quick", "quickly"}:
            end = j + 2
        else:
            k = j
            if t.get(k) == "of":
                k += 1
            if t.get(k) in _DETERMINERS:
                k += 1
            if t.get(k) in _SPEED_ADJ:
                k += 1
            if t.get(k) not in _SPEED_NOUNS:
                return None
            end = k + 1
        self.add("speed_fraction", 100.0 * frac, i, end)
        return end

    def amount(self, i: int) -> int | None:
        """A number (or article / fraction) with a unit, or a bare number that needed one."""
        t = self.t
        negative, first = False, i
        w = t.get(i)
        if w in _NEGATORS and self.number(i + 1) is not None:
            negative, i = True, i + 1
        elif w in _MINUS and _is_digits(t.get(i + 1)) and t.glued(i + 1) and not (
                _is_digits(t.get(i - 1)) and t.glued(i)):
            negative, i = True, i + 1
        parsed = self.number(i)
        if parsed is None:
            return None
        value, j, bare_ok = parsed
        # "two and a half metres"
        if t.get(j) == "and" and t.get(j + 1) in _ARTICLES and t.get(j + 2) in {"half", "quarter"}:
            extra = _FRACTIONS[t.get(j + 2)]
            if self.unit_at(j + 3) is not None:
                value, j = value + extra, j + 3
        # ranges: "2-3 m", "two to three metres", "2 or 3 m", "between 1 and 2 m"
        if t.get(j) in _RANGE_WORDS or (t.get(j) == "and" and t.get(first - 1) == "between"):
            other = self.number(j + 1)
            if other is not None and self.unit_at(other[1]) is not None:
                end = self.unit_at(other[1])[-1]
                self.problem(first, end, "a range, not one number; say one amount")
                return end
        unit = self.unit_at(j, full_words_only=bare_ok == "article")
        if unit is None:
            if bare_ok is True and self.unit_needed(first, j):
                self.problem(first, j, "a number without a unit; say metres, cm, feet or a percent")
                return j
            # skip the number's words ("twenty five" is not read again as "five"); an article is one word
            return j if bare_ok != "article" else None
        kind, factor, end = unit
        value *= factor
        # "a metre and a half"
        if kind == "distance" and t.get(end) == "and" and t.get(end + 1) in _ARTICLES \
                and t.get(end + 2) in {"half", "quarter"}:
            value += _FRACTIONS[t.get(end + 2)] * factor
            end += 3
        if negative:
            value = -value
        self.add(kind, value, first, end)
        return end

    def number(self, i: int) -> tuple[float, int, object] | None:
        """(value, index after, bare) where bare is True for a number that may stand alone,
        "article" for "a"/"an" (a unit word must follow) and False for "one"."""
        t = self.t
        w = t.get(i)
        # "half a metre", "a quarter of a metre", "three quarters of a metre"
        j, num = i, 1.0
        if w in _NUMERATORS and t.get(i + 1) in _FRACTIONS and t.get(i + 1) != "halves":
            num, j = float(_NUMERATORS[w]), i + 1
        if t.get(j) in _FRACTIONS:
            frac = num * _FRACTIONS[t.get(j)]
            k = j + 1
            if t.get(k) == "of":
                k += 1
            if t.get(k) in _ARTICLES:
                k += 1
            if _distance_unit(t, k) is not None:
                return frac, k, "article"
            return None
        if w in _ARTICLES:
            k = i + 1
            if t.get(k) == "good":
                k += 1
            if t.get(k) in _SCALES:
                got = _cardinal(t, i)
                return (got[0], got[1], True) if got else None
            if _distance_unit(t, k, full_words_only=True) is not None:
                return 1.0, k, "article"
            return None
        if w == "good" and t.get(i - 1) in _ARTICLES:
            return None
        got = _cardinal(t, i)
        if got is None:
            return None
        value, j = got
        return value, j, (w != "one")

    def unit_at(self, j: int, full_words_only: bool = False) -> tuple[str, float, int] | None:
        """A unit at token j: (kind, factor, index after)."""
        t = self.t
        w = t.get(j)
        if w == "%":
            return "speed_percent", 1.0, j + 1
        if w in _PERCENT_WORDS:
            return "speed_percent", 1.0, j + 1
        if w == "per" and t.get(j + 1) == "cent":
            return "speed_percent", 1.0, j + 2
        if w in _SPEED_WORDS:
            return "speed_abs", _SPEED_WORDS[w], j + 1
        dist = _distance_unit(t, j, full_words_only)
        if dist is None:
            return None
        metres, k = dist
        per = _per_time(t, k)
        if per is not None:
            return "speed_abs", metres / per[0], per[1]
        return "distance", metres, k

    def unit_needed(self, first: int, j: int) -> bool:
        t = self.t
        before = t.get(first - 1)
        if before in _LABEL_NOUNS or (first > 0 and t.words[first - 1].isalpha()
                                      and self.text[t.starts[first - 1]].isupper() and first > 1):
            return False
        if t.get(j) in _DISTANCE_NEXT:
            return True
        if before in _QUANTITY_LINKS and t.get(first - 2) in _QUANTITY_NOUNS:
            return True
        return before in _QUANTITY_NOUNS

    def add(self, kind: str, value: float, i: int, j: int) -> None:
        start, end, s = self.span(i, j)
        message = _check(kind, value)
        if message:
            self.problems.append(Problem(start, end, s, f'"{s}": {message}'))
        else:
            self.quantities.append(Quantity(kind, float(value), start, end, s))


def _check(kind: str, value: float) -> str | None:
    """The problem with a value of a kind, or None."""
    if not math.isfinite(value):
        return "not a finite number"
    if value < 0:
        return "a negative amount; say how much, in positive numbers"
    if value == 0:
        return "zero is not an amount; say a positive number"
    if kind == "distance":
        if value < MIN_DISTANCE_M:
            return f"{value:g} m is below {MIN_DISTANCE_M:g} m, finer than any map"
        if value > MAX_DISTANCE_M:
            return f"{value:g} m is more than the largest distance read, {MAX_DISTANCE_M:g} m"
    elif kind == "speed_abs":
        if value > MAX_SPEED_MS:
            return f"{value:g} m/s is more than the fastest speed read, {MAX_SPEED_MS:g} m/s"
    elif value > MAX_PERCENT:
        return f"{value:g} % is more than {MAX_PERCENT:g} % of the maximum speed"
    return None


def scan(text: str) -> Scan:
    """Every quantity in ``text`` and every problem, in text order, without raising."""
    if not isinstance(text, str):
        raise InstructionError(f"an instruction must be a string, got {type(text).__name__}")
    return _Scanner(text).run()


def find_quantities(text: str) -> list[Quantity]:
    """The quantities said in ``text`` in text order (see the module docstring for kinds,
    units and words). Raises :class:`QuantityError` (an :class:`InstructionError`) naming
    every nonsense span: negative, zero, out of bounds, vague, a range or without a unit."""
    found = scan(text)
    if found.problems:
        raise QuantityError("; ".join(p.message for p in found.problems), found.problems)
    return list(found.quantities)


def to_percent(q: Quantity, max_speed: float | None) -> float:
    """The speed of ``q`` in percent of the robot's maximum, in (0, 100].

    ``max_speed`` is the robot's maximum in m/s (``--max-speed``); it is needed only for an
    absolute speed, and an absolute speed above it is refused. Raises
    :class:`QuantityError` for a distance, a missing or bad maximum, or more than 100 %.
    """
    if q.kind in ("speed_percent", "speed_fraction"):
        return q.value
    if q.kind != "speed_abs":
        raise QuantityError(f'"{q.text}": a distance, not a speed')
    if max_speed is None:
        raise QuantityError(f'"{q.text}": an absolute speed needs the robot\'s maximum: give '
                            f'--max-speed M/S')
    if isinstance(max_speed, bool) or not isinstance(max_speed, (int, float)) \
            or not math.isfinite(max_speed) or max_speed <= 0:
        raise QuantityError(f"--max-speed must be a positive number of m/s, got {max_speed!r}")
    percent = 100.0 * q.value / float(max_speed)
    if percent > MAX_PERCENT + 1e-9:
        raise QuantityError(f'"{q.text}" is faster than the robot\'s maximum '
                            f'(--max-speed {max_speed:g} m/s)')
    return min(percent, MAX_PERCENT)

