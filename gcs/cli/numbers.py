"""argparse types for numeric flags: a value that is not a finite number inside its range is
refused when the command line is read (exit 2, naming the flag), before anything runs."""
from __future__ import annotations

import argparse
import math


def real(lo: float, hi: float, lo_open: bool = False, what: str = "value"):
    """A finite float in [lo, hi] (or (lo, hi] with ``lo_open``)."""
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(v) or v > hi or v < lo or (lo_open and v == lo):
            raise argparse.ArgumentTypeError(f"{what} {text} is out of range (expected {'(' if lo_open else '['}{lo:g}, {hi:g}])")
        return v
    parse.__name__ = "number"
    return parse


def whole(lo: int, hi: int):
    """An integer in [lo, hi]."""
    def parse(text: str) -> int:
        try:
            v = int(text) if len(text) <= 20 else None
        except ValueError:
            v = None
        if v is None:
            raise argparse.ArgumentTypeError(f"{text[:30]!r} is not an integer")
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{v} is out of range (expected {lo}..{hi})")
        return v
    parse.__name__ = "integer"
    return parse


TIME_LIMIT = real(0.0, 86_400.0, lo_open=True, what="time limit")   # s
SEED = whole(0, 2**31 - 1)                       # SCIP's and NumPy's seed range
