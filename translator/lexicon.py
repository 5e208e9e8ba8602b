"""The phrases operators use for the mission's safety-relevant parts, in one place: the data
generator writes its training sentences with them and the station's checks recognise them
(``station``: a keep-out never read as a visit, a corridor never read as an avoidance; ``units``:
a ceiling never read as a floor). A slot ``{a}`` / ``{g}`` / ``{c}`` is where the region's name
goes, ``{v}`` a number and ``{m}`` its unit."""
from __future__ import annotations

import re

KEEP_OUT_VERBS = [
    "avoid {a}", "dodge {a}", "skirt {a}", "steer around {a}", "steer clear of {a}", "keep away from {a}",
    "give {a} a wide berth", "stay out of {a}", "don't go near {a}", "do not go near {a}", "keep clear of {a}",
    "never enter {a}", "never fly over {a}", "do not overfly {a}", "don't overfly {a}", "stay away from {a}",
    "keep out of {a}", "do not enter {a}", "don't enter {a}", "keep well clear of {a}", "avoid {a} at all times",
    "at no time enter {a}", "under no circumstances enter {a}", "stay off {a}", "route around {a}", "go around {a}",
    "bypass {a}", "never cross {a}", "do not cross into {a}", "stay clear of {a} the whole time",
    "keep your distance from {a}", "avoid {a} for the whole mission", "do not fly over {a}",
    "keep out of {a} throughout", "stay well away from {a}", "keep off {a}", "keep clear of {a} at all times",
    "never go into {a}", "never fly into {a}", "do not fly into {a}", "don't fly into {a}", "don't go into {a}",
    "avoid entering {a}", "avoid overflying {a}", "avoid flying over {a}", "keep out of {a} for the entire flight",
    "stay outside {a}", "remain outside {a} at all times", "remain clear of {a}", "circumvent {a}",
    "fly around {a}, never through it", "route clear of {a}", "plan around {a}", "give {a} a big margin",
    "consider {a} a no-go area", "consider {a} off limits", "regard {a} to be a no-fly zone",
    "stay out of {a} no matter what", "never penetrate {a}", "do not penetrate {a}", "do not intrude into {a}",
    "never violate {a}", "keep {a} off your route", "leave {a} alone", "stay off {a} the whole flight",
    "never overfly {a}", "don't pass over {a}", "don't cross over {a}", "avoid passing through {a}",
    "do not transit {a}", "don't transit through {a}", "never route through {a}", "steer wide of {a}",
    "keep a safe distance from {a}", "don't even think about entering {a}", "do not breach {a}",
    "avoid {a} throughout the flight", "never enter {a} at any point", "stay clear of {a} from start to finish",
    "keep away from {a} for the entire mission",
]

KEEP_OUT_STATEMENTS = [
    "no overflight of {a}", "{a} is off limits", "{a} is a no-go", "{a} is no-go", "no entry into {a}",
    "{a}: keep out", "{a} must be avoided", "{a} must never be entered", "no flying over {a}", "nothing over {a}",
    "{a} is closed to us", "stay-out area: {a}", "{a} is a no-fly zone", "{a} is restricted",
    "{a} is restricted airspace", "{a} is out of bounds", "{a} is strictly off limits", "{a}: avoid it",
    "{a} counts as a no-go area", "{a}: no entry", "no entry to {a} at any time", "{a} is a keep-out area",
    "{a} is not ours to enter", "{a} is closed", "{a} is hot, stay out", "{a} is a hazard, stay out",
    "{a} is not to be entered", "{a} is not to be overflown", "{a} must be avoided at all times",
    "absolutely no entry into {a}", "under no circumstances is {a} to be entered", "no overflying {a}",
    "nothing goes over {a}", "entry into {a} is prohibited", "{a} is prohibited airspace", "{a} = no go",
    "{a}: no-go area", "{a} is designated a keep-out zone", "{a} is a stay-out area for this flight",
    "{a} has been closed off, stay out of it", "{a} is an exclusion zone", "flight over {a} prohibited",
    "{a} off limits for the whole flight", "no incursion into {a}", "zero entries into {a}",
    "{a} must not be entered", "{a} to be avoided throughout", "{a} is do-not-enter",
]

KEEP_OUT_GROUP_VERBS = [
    "avoid all {g}", "stay clear of every one of the {g}", "keep out of all {g}", "never enter any of the {g}",
    "avoid the {g}", "stay out of all {g}", "keep away from the {g}", "steer clear of all {g}", "dodge the {g}",
    "do not enter any {g}", "give the {g} a wide berth", "stay out of the {g}", "respect all {g}",
    "route around the {g}", "keep clear of all {g}", "never fly into the {g}", "avoid every one of the {g}",
    "stay away from all {g}", "keep clear of the {g}", "stay clear of any {g}", "never enter the {g}",
    "do not fly into any of the {g}", "don't enter any of the {g}", "keep out of every one of the {g}",
    "stay outside all {g}", "remain outside all {g}", "avoid any and all {g}", "respect the {g}",
    "steer around all {g}", "route around all {g}", "stay well away from the {g}", "keep your distance from all {g}",
    "never fly through any of the {g}", "do not cross into any {g}", "avoid all of the {g}",
    "give all {g} a wide berth", "keep off all {g}", "stay out of any {g}", "avoid the {g} at all times",
    "never go into any {g}", "don't fly over any of the {g}", "keep away from all {g} the whole time",
    "avoid all the {g} for the whole mission", "bypass all {g}", "fly around all {g}",
    "stay clear of all the {g} throughout",
]

KEEP_OUT_GROUP_STATEMENTS = [
    "all {g} are off limits", "no entry into any {g}", "{g} are off limits", "the {g} are a no-go",
    "no overflight of the {g}", "no entry into the {g}", "{g}: keep out", "{g} are a no-go",
    "all {g} must be avoided", "every one of the {g} is off limits", "none of the {g} may be entered",
    "all {g} are stay-out areas", "{g} are strictly off limits", "all {g} are keep-out",
    "no flying into any of the {g}", "all {g} closed to us", "the {g} must not be entered", "nothing inside the {g}",
    "zero incursions into the {g}", "{g} to be avoided throughout", "all {g} are to be respected",
]

STAY_IN_VERBS = [
    "stay inside {c}", "remain within {c}", "keep to {c}", "fly only inside {c}", "never leave {c}", "never off {c}",
    "don't leave {c}", "don't stray out of {c}", "don't stray from {c}", "never stray from {c}", "without leaving {c}",
    "stay in {c} the whole time", "do not leave {c}", "keep inside {c} at all times", "stick to {c}", "remain in {c}",
    "confine the flight to {c}", "fly within {c} only", "stay within the bounds of {c}", "don't stray outside {c}",
    "keep the drone inside {c}", "use {c} only", "stay in {c} throughout", "keep within {c}",
    "stay within {c} at all times", "fly inside {c} the entire time", "never stray out of {c}",
    "stay in {c} for the whole flight", "keep the aircraft within {c}", "don't leave {c} at any point",
    "do not exit {c}", "never exit {c}", "remain inside {c} throughout the mission", "keep to the confines of {c}",
    "stay inside the boundaries of {c}", "fly strictly within {c}", "operate only within {c}",
    "restrict the flight to {c}", "limit yourself to {c}", "keep all flying inside {c}",
    "stay in {c} from start to finish", "remain in {c} the entire flight", "keep inside {c} the whole way",
    "fly the whole mission inside {c}", "stay within {c} no matter what", "only fly inside {c}",
    "keep strictly inside {c}", "keep the UAV within {c} throughout", "do not fly outside {c}",
    "don't fly outside {c}", "never go outside {c}", "stay on the inside of {c}", "stay within the limits of {c}",
    "keep it inside {c}", "remain within {c} at all times", "keep the flight path inside {c}",
    "keep every leg inside {c}", "stay inside {c} for the entire mission", "fly only within the bounds of {c}",
    "stick inside {c}", "stay inside {c} every moment of the flight", "confine yourself to {c}",
    "restrict all movement to {c}", "operate inside {c} only", "do not depart {c}",
    "stay in {c} throughout the flight", "route only through {c}", "never wander outside {c}", "fly only along {c}",
]

STAY_IN_STATEMENTS = [
    "{c} only", "no leaving {c}", "transit via {c} only", "{c} at all times", "{c} at all times, no exceptions",
    "inside {c} only", "within {c} only", "no excursions outside {c}", "no flying outside {c}", "no exits from {c}",
    "{c}: stay inside", "{c} is the only permitted airspace", "confined to {c}", "flight restricted to {c}",
    "{c} for the whole flight", "operations inside {c} only", "the drone stays in {c} throughout",
    "{c} must not be left", "{c} is not to be left at any time", "{c} is the keep-in zone",
    "{c} is your keep-in geofence", "never outside {c}", "nothing outside {c}", "entire flight within {c}",
    "whole mission inside {c}", "the UAV must remain inside {c}", "{c} the whole time", "{c} the entire time",
    "{c} throughout", "{c} the whole way", "{c} all the way", "{c} for the whole sortie",
]

FLOOR_VERBS = [
    "stay above {v} {m}", "keep altitude above {v} {m}", "fly no lower than {v} {m}", "stay at least {v} {m} high",
    "hold altitude above {v} {m}", "don't go below {v} {m}", "never drop below {v} {m}", "keep {v} {m} or higher",
    "stay at or above {v} {m}", "maintain at least {v} {m}", "keep above {v} {m}",
    "keep at least {v} {m} of altitude", "stay higher than {v} {m}", "fly above {v} {m}",
    "don't descend below {v} {m}", "do not go lower than {v} {m}", "never fly lower than {v} {m}",
    "hold a minimum of {v} {m}", "keep the altitude at {v} {m} or more", "stay no lower than {v} {m}",
    "maintain {v} {m} or above", "keep it above {v} {m}", "remain above {v} {m}", "stay up above {v} {m}",
    "never sink below {v} {m}", "keep a floor of {v} {m}",
]

FLOOR_STATEMENTS = [
    "floor {v} {m}", "altitude floor {v} {m}", "minimum altitude {v} {m}", "min alt {v} {m}", "hard deck {v} {m}",
    "{v} {m} minimum", "not below {v} {m}", "no lower than {v} {m}", "{v} {m} floor", "minimum height {v} {m}",
    "height at least {v} {m}", "altitude {v} {m} or more", "above {v} {m} at all times", "at least {v} {m} up",
    "lowest allowed altitude {v} {m}", "alt floor {v} {m}", "never under {v} {m}", "{v} {m} or higher",
]

CEILING_VERBS = [
    "stay below {v} {m}", "do not exceed {v} {m} altitude", "fly no higher than {v} {m}", "keep under {v} {m}",
    "cap altitude at {v} {m}", "don't climb above {v} {m}", "never go above {v} {m}", "stay at or below {v} {m}",
    "keep it under {v} {m}", "stay under {v} {m}", "don't go higher than {v} {m}", "stay lower than {v} {m}",
    "keep below {v} {m}", "never climb above {v} {m}", "do not go above {v} {m}", "don't exceed {v} {m}",
    "keep the altitude at or under {v} {m}", "remain below {v} {m}", "hold altitude under {v} {m}",
    "stay beneath {v} {m}", "cap the height at {v} {m}", "limit altitude to {v} {m}", "keep it at {v} {m} or lower",
    "never fly higher than {v} {m}", "do not climb higher than {v} {m}", "keep height under {v} {m}",
    "keep it low, below {v} {m}",
]

CEILING_STATEMENTS = [
    "ceiling {v} {m}", "altitude ceiling {v} {m}", "max altitude {v} {m}", "max alt {v} {m}", "{v} {m} ceiling",
    "no higher than {v} {m}", "altitude limit {v} {m}", "max height {v} {m}", "height limit {v} {m}",
    "ceiling of {v} {m}", "{v} {m} max altitude", "below {v} {m} at all times", "no more than {v} {m} up",
    "not above {v} {m}", "alt cap {v} {m}", "upper altitude limit {v} {m}", "{v} {m} or lower", "never over {v} {m}",
    "height capped at {v} {m}", "altitude at most {v} {m}",
]


# Which way a height limit goes, from the words right before its number ("below 20 m", "hard deck 30 m")
# or right after it ("30 m max"); ``units.height_limits`` reads them.
CEILING_CUES = ("below", "under", "beneath", "lower than", "less than", "max", "maximum", "at most", "up to",
                "ceiling", "cap", "capped", "limit", "limited to")
FLOOR_CUES = ("above", "over", "higher than", "more than", "greater than", "at least", "min", "minimum", "floor",
              "exceed", "exceeds", "exceeding", "hard deck", "lowest allowed", "lower limit")
AFTER_CUES = {"max": "ceiling", "maximum": "ceiling", "ceiling": "ceiling", "or below": "ceiling",
              "or lower": "ceiling", "or less": "ceiling", "min": "floor", "minimum": "floor", "floor": "floor", "or above": "floor",
              "or higher": "floor", "or more": "floor"}


# Inflections and short forms the templates above do not spell out ("staying out of", "don't go
# into"): cue words right before the region.
NOT = r"(?:n't|\bnot|\bnever|\bdont)"
STAY_IN_CUE = (r"(?:\b(?:stay|remain|keep)\s+(?:in|inside|within|to|on|over)|\b(?:fly|be)\s+(?:in|inside|within)|"
               r"\bstick\s+to|\bconfined\s+to|\bfollow(?:ing)?|\b(?:fly|stay|keep)\s+(?:only\s+)?along|\bonly\s+along|"
               + NOT + r"\s+leave|\binside|\bwithin)\s+(?:the\s+)?")
KEEP_OUT_CUE = (r"(?:\bavoid(?:ing)?|\b(?:stay|stays|staying|keep|keeping|remain|remaining)\s+"
                r"(?:out\s+of|clear\s+of|away\s+from)|\bsteer\s+clear\s+of|(?:" + NOT + r"|\bwithout(?:\s+ever)?)"
                r"\s+(?:enter(?:ing)?|go(?:ing)?\s+(?:into|in|over)|fly(?:ing)?\s+(?:into|over|through)|overfly(?:ing)?|"
                r"cross(?:ing)?(?:\s+(?:into|over))?|touch(?:ing)?))\s+(?:the\s+)?")


def _words(s: str) -> str:
    """A template's fixed words as a pattern: any run of spaces, an apostrophe optional."""
    out = []
    for piece in re.split(r"(\s+)", s):
        out.append(r"\s*" if piece.isspace() else re.escape(piece).replace("'", "'?"))
    return "".join(out)


_CLAUSE_START = r"(?:^|(?<=[.,;:!?(-])\s*|(?<![\w-])(?:and|but|also|while|plus|note|remember)\s+)"


_THROUGHOUT = (r"(?:\s+(?:(?:for\s+)?the\s+(?:whole|entire)\s+(?:way|time|flight|mission|sortie|job)|at\s+all\s+times|"
               r"throughout|only))?")


class Recogniser:
    """``said(text) -> set of names`` that the text puts in one of ``templates``' slot (or right
    after ``cue``); names are the station's placeholders ('nofly_1'). ``spans(text)`` says where."""

    def __init__(self, templates: list[str], slot: str, cue: str | None = None, name: str = r"[a-z]+_\d+",
                 lists: bool = False):
        self.pats, self.name = [], name
        self.lists = re.compile(r"(?:(?:\s*,\s*|\s*,?\s+(?:and|or|&)\s+)(?:the\s+)?" + name + r"\b)+",
                                re.IGNORECASE) if lists else None
        for t in templates:
            before, after = t.split("{" + slot + "}")
            # a statement that starts with the name ("{c} only", "{a} is off limits") starts a clause
            lead = (r"(?<![\w-])" + _words(before.strip()) + r"\s+") if before.strip() else _CLAUSE_START
            trail = (r"\s*" + _words(after.strip())) if after.strip() else ""
            if after[:1] in (":", ",", ";"):
                trail = _words(after.strip())
            self.pats.append(re.compile(lead + r"(?:the\s+)?(?P<r>" + name + r")\b" + trail + _THROUGHOUT, re.IGNORECASE))
        if cue:
            self.pats.append(re.compile(cue + r"(?P<r>" + name + r")\b" + _THROUGHOUT, re.IGNORECASE))

    def __call__(self, text: str) -> set[str]:
        out = set()
        for p in self.pats:
            for m in p.finditer(text):
                out.add(m.group("r"))
                if self.lists:      # "keep clear of A and the B": each region of the list
                    more = self.lists.match(text, m.end("r"))
                    out |= set(re.findall(self.name, more.group())) if more else set()
        return out

    def spans(self, text: str) -> list[tuple[int, int, str]]:
        """(start, end, name) of each phrase that says it, the longest where they overlap."""
        found = sorted(((m.start(), m.end(), m.group("r")) for p in self.pats for m in p.finditer(text)),
                       key=lambda t: (t[0], -t[1]))
        out: list[tuple[int, int, str]] = []
        for s, e, n in found:
            if out and s < out[-1][1]:
                if e > out[-1][1] and s == out[-1][0]:
                    out[-1] = (s, e, n)
                continue
            out.append((s, e, n))
        return out


keeps_out = Recogniser(KEEP_OUT_VERBS + KEEP_OUT_STATEMENTS, "a", KEEP_OUT_CUE, lists=True)
keeps_in = Recogniser(STAY_IN_VERBS + STAY_IN_STATEMENTS, "c", STAY_IN_CUE)


# Words that leave the order of visits to the vehicle, and the ones that set it.
ANY_ORDER = ("in any order", "any order", "order up to you", "order is up to you", "whatever order",
             "order doesn't matter", "order does not matter", "no particular order", "in either order",
             "order of your choice", "your choice of order", "don't care about the order", "order is your call",
             "at your discretion", "sequence is up to you", "sequence up to you", "sequence doesn't matter",
             "sequence does not matter", "whatever sequence", "in no particular sequence", "order is not important",
             "any sequence", "whichever order", "whichever sequence", "no set order", "no specific order",
             "order not important", "order is flexible", "flexible order", "order of your choosing",
             "order's up to you", "order's your call", "you pick the order", "you choose the order",
             "your call on the order", "don't mind the order", "don't mind which order", "doesn't matter which order",
             "any way round", "whichever way round")
# Words that say the visits go in the order named.
IN_ORDER = re.compile(r"\bin\s+(?:that|this|the\s+given|the\s+listed|the\s+same)\s+(?:exact\s+)?(?:order|sequence)\b|"
                      r"\bin\s+(?:exact\s+|strict\s+)?(?:order|sequence)\b(?!\s+(?:to|for)\b)|\bone\s+after\s+(?:the\s+)?other\b",
                      re.IGNORECASE)
_PH = r"(?:the\s+)?(?P<{}>[a-z]+_\d+)\b"
THEN = re.compile(_PH.format("a") + r"\s*,?\s+(?:and\s+)?(?:then|after\s+that|afterwards|followed\s+by)\s*,?\s+"
                  r"(?:to\s+|over\s+|on\s+to\s+)?" + _PH.format("b"),
                  re.IGNORECASE)
EITHER = re.compile(r"\beither\s+" + _PH.format("a") + r"\s*,?\s+or\s+" + _PH.format("b"), re.IGNORECASE)
# "radar or localizer inside 150 s": two places joined by 'or' with nothing between them are a choice too
OR = re.compile(_PH.format("a") + r"\s*,?\s+or\s+" + _PH.format("b"), re.IGNORECASE)


# Ways of leaving the order open that say "either" or "first" ("either order", "either one first"),
# which a reader would take for a choice or an order: written as "in any order" before the model reads.
_ORDER_OPEN = re.compile(r"(?:\bin\s+)?\b(?:either\s+(?:order|way\s+round|one\s+first)|whichever\s+(?:order|first|one\s+first)|"
                         r"any\s+sequence|in\s+no\s+set\s+order|order\s+of\s+your\s+choosing)\b", re.IGNORECASE)


def plain_order(text: str) -> tuple[str, list[str]]:
    """The text with its ways of leaving the order open written as "in any order", and a note for each."""
    notes = [f"read {m.group()!r} as 'in any order'" for m in _ORDER_OPEN.finditer(text)]
    return _ORDER_OPEN.sub("in any order", text), notes


def any_order(text: str) -> str | None:
    """The words that leave the order open, if the text has them."""
    low = " ".join(text.lower().split())
    return next((p for p in ANY_ORDER if p in low), None)


# Words that ask for a height or a speed limit, or for a hold, and need a number to be one: a limit
# without its number is asked back, never guessed; a hold the reading drops is a misreading.
HEIGHT_LIMIT = re.compile(r"\b(?:(?:minimum|min|maximum|max|safe)\s+(?:height|altitude|alt)|(?:height|altitude)\s+"
                          r"(?:limit|cap|floor|ceiling|restriction)|the\s+(?:ceiling|floor|hard\s+deck)|"
                          r"too\s+(?:high|low))\b", re.IGNORECASE)
SPEED_LIMIT = re.compile(r"\b(?:(?:minimum|min|maximum|max|top|safe)\s+speed|speed\s+(?:limit|cap|restriction)|"
                         r"(?:keep|hold|bring)\s+(?:the\s+|your\s+|its\s+)?speed\s+down|"
                         r"slow(?:ly)?|too\s+(?:fast|quick(?:ly)?))\b", re.IGNORECASE)
HOLD = re.compile(r"\b(?:hover(?:s|ing|ed)?|loiter(?:s|ing|ed)?|orbit(?:s|ing|ed)?|circl(?:e|es|ing|ed)\s+(?:over|above|around|round)|"
                  r"linger(?:s|ing)?|dwell(?:s|ing)?|keep\s+station|hold(?:ing)?\s+(?:position|over|above|there)|"
                  r"sit(?:ting)?\s+(?:over|above|on|there))\b", re.IGNORECASE)


# Radio short forms, spelt out before anything reads the instruction ("then RTB by 9 minutes").
ABBREVIATIONS = {"rtb": "return to base", "rth": "return home", "rtl": "return to the launch point"}
_ABBREVIATION = re.compile(r"\b(" + "|".join(ABBREVIATIONS) + r")\b", re.IGNORECASE)


# "RTB to the lodge" names where: only the verb is spelt out there, else a 'base' is invented.
_ABBREVIATION_TO = re.compile(r"\b(" + "|".join(ABBREVIATIONS) + r")\b(?=\s+(?:back\s+)?(?:to|at|into|onto|over)\b)",
                              re.IGNORECASE)


# Typed in a hurry: the words the training phrasings spell in full. Lowercase "u"/"ur" only (a capital U
# may be a region's name).
SHORT_FORMS = {"u": "you", "ur": "your", "dont": "don't", "cant": "can't", "wont": "won't", "didnt": "didn't",
               "youre": "you're", "till": "until", "til": "until", "thru": "through", "b4": "before",
               "pls": "please", "plz": "please", "w/o": "without", "w/": "with", "pt": "point", "stn": "station",
               "bldg": "building"}
_SHORT_FORM = re.compile(r"(?<![\w/])(?:(?-i:u|ur)|(?i:" + "|".join(re.escape(k) for k in sorted(SHORT_FORMS, key=len, reverse=True)
                         if k not in ("u", "ur")) + r"))(?![\w'])(?!/)")


# "water tank > lot B > library roof": an arrow between two places is the order of the visits ("> 30 m"
# with a number after it is a bound, left alone).
_ARROW = re.compile(r"(?<=[\w)])\s*(?:->|=>|\u2192|>)\s*(?=[A-Za-z])")


# Who a radio call is for ("Harbour drone,", "Air 1:", "Control to drone one:"): not part of the mission (a
# word of it may be a region's: "Harbour" is half of two harbour regions).
_ADDRESSEE = re.compile(r"^\s*(?:[\w'-]+\s+){0,3}?(?:drone|uav|aircraft|air|unit|bird)(?:\s+(?:\d+|one|two|three|[A-Z]\w*))?"
                        r"\s*[,:]\s*", re.IGNORECASE)


# Spoken forms of a choice and of a time: "A or B, one of the two," says the 'or' again; "by minute four"
# is "by four minutes".
_ONE_OF_TWO = re.compile(r",?\s*\bone\s+of\s+the\s+(?:two|2)\b(?=\s*(?:[,;:.!?]|$))", re.IGNORECASE)   # an aside only:
# "one of the two lookout towers" names the choice itself
# "check in at ops": the word after it is a place (said with its article, a part of a name is read as one:
# 'ops' for the ops checkpoint, though 'ops' is also a word the phrasings use, "from ops:")
CHECK_IN_AT = re.compile(r"\b(?:check(?:ing|s)?[\s-]+in|report(?:ing|s)?(?:[\s-]+in)?|sign(?:ing|s)?[\s-]+in)\s+(?:at|with)\s+"
                         r"(?P<the>(?:the|a|an)\s+)?(?=[A-Za-z])(?!(?:the|a|an)\b)", re.IGNORECASE)
# "hold between 10 and 45 metres", "hold above 80 feet throughout": a height kept, not a hover
# ("hold altitude between 25 and 50 m" is the phrasings' own, which the model reads: left as said)
_HOLD_HEIGHT = re.compile(r"\bhold(?:ing)?(?=\s+(?:between|above|below|under|over|"
                          r"at\s+least|at\s+most)\s+\d+(?:\.\d+)?\s*(?:(?:and|to|-)\s*\d+(?:\.\d+)?\s*)?(?:m|metres|meters|ft|"
                          r"feet)\b)", re.IGNORECASE)


def hold_as_stay(text: str) -> tuple[str, list[str]]:
    """'hold' said of a height band or a bound (numbers in digits) as 'stay', and a note for each."""
    notes = [f"read {m.group()!r} before a height as 'stay'" for m in _HOLD_HEIGHT.finditer(text)]
    return _HOLD_HEIGHT.sub("stay", text), notes


# "loiter on station above the tanks", "7 mph speed limit on site": where the vehicle is, not a place named
_ON_SITE = re.compile(r"\s+on[\s-](?:station|site|scene)\b(?!\s+(?:\d|[a-z]+_\d))", re.IGNORECASE)
_THE_HOUR = re.compile(r"\b(?:within|inside(?:\s+of)?|in\s+under|under)\s+the\s+hour\b", re.IGNORECASE)
# "A within 80 s or, failing that, B within 100 s", "A by 60; if not, B by 90": a choice said as a fallback
_FALLBACK = re.compile(r"\s*(?:,\s*|;\s*|\bor\s*,?\s*)(?:failing\s+that|if\s+not|if\s+that\s+fails|else|if\s+(?:you|it)\s+"
                       r"(?:can't|cannot|can\s+not)(?:\s+(?:make\s+it|get\s+there|do\s+it))?|if\s+(?:it's|it\s+is)\s+(?:occupied|"
                       r"busy|blocked|closed|taken|in\s+use|unavailable|not\s+free))\s*,\s*|\s+or\s+else\s+",
                       re.IGNORECASE)
_MINUTE_N = re.compile(r"\b(by|at|until|till|before|from|between|and|after|to|past)\s+min(?:ute)?\s+(\d+|one|two|three|"
                       r"four|five|six|seven|eight|nine|ten|eleven|twelve|fifteen|twenty|thirty)\b", re.IGNORECASE)
# (only after a word that says when: "a minute thirty" is ninety seconds)


def spell_out(text: str) -> tuple[str, list[str]]:
    """The text with its radio and chat short forms spelt out, and a note for each."""
    notes = []
    notes += [f"read {m.group().strip(' ,')!r} as the choice the 'or' says" for m in _ONE_OF_TWO.finditer(text)]
    text = _ONE_OF_TWO.sub("", text)
    text = CHECK_IN_AT.sub(lambda m: m.group() if m.group("the") else m.group() + "the ", text)
    notes += [f"read {m.group().strip()!r} as said of the whole mission" for m in _ON_SITE.finditer(text)]
    text = _ON_SITE.sub("", text)
    notes += [f"read {m.group()!r} as 'within 1 hour'" for m in _THE_HOUR.finditer(text)]
    text = _THE_HOUR.sub("within 1 hour", text)
    notes += [f"read {m.group().strip(' ,;')!r} as 'or'" for m in _FALLBACK.finditer(text)]
    text = _FALLBACK.sub(" or ", text)
    notes += [f"read {m.group()!r} as '{m.group(1)} {m.group(2)} minutes'" for m in _MINUTE_N.finditer(text)]
    text = _MINUTE_N.sub(lambda m: f"{m.group(1)} {m.group(2)} minutes", text)
    call = _ADDRESSEE.match(text)
    if call and call.end() < len(text):
        notes.append(f"read {call.group().strip()!r} as who the call is for")
        text = text[call.end():]
    notes += [f"read {m.group()!r} as {SHORT_FORMS[m.group().lower()]!r}" for m in _SHORT_FORM.finditer(text)]
    text = _SHORT_FORM.sub(lambda m: SHORT_FORMS[m.group().lower()], text)
    notes += [f"read {m.group().strip()!r} as 'then'" for m in _ARROW.finditer(text)]
    text = _ARROW.sub(", then ", text)
    notes += [f"read {m.group()!r} as 'return'" for m in _ABBREVIATION_TO.finditer(text)]
    text = _ABBREVIATION_TO.sub("return", text)
    found = list(dict.fromkeys(m.group() for m in _ABBREVIATION.finditer(text)))
    return (_ABBREVIATION.sub(lambda m: ABBREVIATIONS[m.group().lower()], text),
            notes + [f"read {a!r} as {ABBREVIATIONS[a.lower()]!r}" for a in found])


# A deadline for the whole mission ("all done within 180 steps", "the whole thing must be done by
# 100 steps", "wrap up within 480 steps"): nothing of the mission may last past it.
WHOLE_DEADLINE = re.compile(r"\b(?:(?:all|everything|the\s+whole\s+(?:thing|mission|job|flight)|the\s+mission)"
                            r"(?:\s+(?:must|has\s+to|should|needs?\s+to)\s+be)?(?:\s+(?:done|finished|complete|"
                            r"completed|over|wrapped\s+up))?|finish(?:ing|ed)?(?:\s+everything)?|be\s+done|"
                            r"wrap(?:ping)?\s+(?:it\s+)?up|done)\s+(?:with)?(?:in|inside|by|before)\s+(?P<n>\d+)\s+"
                            r"(?:time[\s-]?)?steps?\b", re.IGNORECASE)


# An operator correcting themselves mid-sentence ("within 90 s... no, make it two minutes"): which of
# the two is meant is asked back, never picked.
CORRECTION = re.compile(r"(?:\bno\s*,?\s+(?:make\s+(?:it|that)|i\s+mean|wait)|\bcorrection\b|\bi\s+mean\b|"
                        r"\bscratch\s+that\b|\bsorry\s*,?\s+(?:make|i\s+mean))", re.IGNORECASE)


# Read apart by the station (translator/station.py): a speed limit's words, where one part of a mission
# ends and the next begins, a return, an arrival with a deadline then a hold.
# "get to A within 180 steps and loiter there 60 steps": the deadline is the arrival's, the hold follows it.
ARRIVE_THEN_HOLD = re.compile(
    r"\b(?:reach|get\s+(?:to|over|on|onto|above)|be\s+(?:at|on|over|above|in)|arrive\s+(?:at|over|on)|"
    r"fly\s+(?:to|over)|go\s+(?:to|over)|head\s+(?:to|over)|make\s+it\s+to|proceed\s+to)\s+(?:the\s+)?"
    r"(?P<r>[a-z]+_\d+)\b\s*,?\s+(?:within|in|inside|by|before|under)\s+(?P<t>\d+)\s+steps?\b\s*,?\s+(?:and\s+)?"
    r"(?:then\s+)?(?:hover|loiter|hold|orbit|circle|sit|stay|remain|wait|park|linger|keep)(?:s|ing)?(?:\s+it)?"
    r"(?:\s+(?:there|over\s+it|at\s+it|above\s+it|on\s+it|over\s+there))?\s+(?:for\s+)?(?:a\s+(?:full\s+)?)?"
    r"(?P<h>\d+)\s+steps?\b", re.IGNORECASE)
SPEED_CAP = re.compile(r"\b(?:max(?:imum)?|limit|cap|top|under|below|at\s+most|up\s+to|no\s+(?:faster|more)|"
                       r"not?\s+(?:over|exceed|above|more)|exceed(?:ing)?|slower|less\s+than|within)\b", re.IGNORECASE)
SPEED_MIN = re.compile(r"\b(?:min(?:imum)?|at\s+least|faster\s+than|no\s+slower|above|over)\b", re.IGNORECASE)
SPEED_NEGATED = re.compile(r"\b(?:no|not|never|nothing|\w+n't(?:\s+\w+)?)\s+(?:go\s+)?(?:faster|over|above|more)\b", re.IGNORECASE)
# Where one part of a mission ends and the next begins: a sentence's end, or 'then' / 'after that'.
PHASE_CUT = re.compile(r"\s*(?:[.;!?]+\s+(?:(?:and\s+)?(?:then|after\s+that|afterwards)\b,?\s*)?|"
                       r",?\s+(?:and\s+)?(?:then|after\s+that|afterwards)\b,?\s*)", re.IGNORECASE)
RETURN = re.compile(r"^(?:return|come\s+back|be\s+back|back|head\s+back|fly\s+back|get\s+back|go\s+home|home_\d+\b|"
                    r"recover|home)\b", re.IGNORECASE)
