"""Numbers with units, as the CLI takes them: ``"1cm"``, ``"10mm"``, ``"1.10d"``, ``"30deg"``.

A plain number is CGS (cm, s) or degrees, as in the paper. Lengths in bead diameters (``d``)
convert with the run's bead diameter (a filter's: its ``diameter``, the paper's 0.1 cm bead by
default). The units and their factors are those of units.json, the same file the CLI is built from,
so the two cannot drift.
"""

import json
import math
import os
import re

PAPER_DIAMETER_CM = 0.1

with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "units.json")) as _spec:
    _GRAMMAR = json.load(_spec)

_NUMBER = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
_LENGTH_CM = dict(_GRAMMAR["length_cm"])
_IN_DIAMETERS = _GRAMMAR["length_in_diameters"]
_TIME_S = dict(_GRAMMAR["time_s"])
_ANGLE_DEG = dict(_GRAMMAR["angle_deg"])


class UnitError(ValueError):
    """A value that cannot be read: names the parameter, what it expects and what it got."""


def _split(value, name):
    if isinstance(value, bool):
        raise UnitError(f"{name}: expected a number, got {value!r}")
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise UnitError(f"{name}: expected a finite number, got {value!r}")
        return float(value), ""
    match = re.fullmatch(_NUMBER + r"\s*([a-z]*)", str(value).strip())
    if not match:
        raise UnitError(f"{name}: expected a number with an optional unit, got {value!r}")
    number = float(match.group(1))
    if not math.isfinite(number):
        raise UnitError(f"{name}: expected a finite number, got {value!r}")
    return number, match.group(2)


def length_cm(value, name, diameter_cm=PAPER_DIAMETER_CM):
    """A length in cm; accepts cm, mm, m, um and d (bead diameters)."""
    number, unit = _split(value, name)
    if unit == _IN_DIAMETERS:
        return number * diameter_cm
    if unit not in _LENGTH_CM:
        known = ", ".join(u for u in list(_LENGTH_CM) + [_IN_DIAMETERS] if u)
        raise UnitError(f"{name}: unknown length unit {unit!r} in {value!r} ({known})")
    return number * _LENGTH_CM[unit]


def length_over_d(value, name, diameter_cm=PAPER_DIAMETER_CM):
    """A length in bead diameters (the plate gap ε/d): ``"1.10d"``, a plain ratio, or a length."""
    number, unit = _split(value, name)
    if unit in ("", _IN_DIAMETERS):
        return number
    return length_cm(value, name, diameter_cm) / diameter_cm


def time_s(value, name):
    number, unit = _split(value, name)
    if unit not in _TIME_S:
        known = ", ".join(u for u in _TIME_S if u)
        raise UnitError(f"{name}: unknown time unit {unit!r} in {value!r} ({known})")
    return number * _TIME_S[unit]


def angle_deg(value, name):
    number, unit = _split(value, name)
    if unit not in _ANGLE_DEG:
        raise UnitError(f"{name}: unknown angle unit {unit!r} in {value!r} (deg)")
    return number * _ANGLE_DEG[unit]


def plain(value, name):
    number, unit = _split(value, name)
    if unit:
        raise UnitError(f"{name}: expected a plain number, got {value!r}")
    return number
