"""Numbers with units, as the CLI takes them: ``"1cm"``, ``"10mm"``, ``"1.10d"``, ``"30deg"``.

A plain number is CGS (cm, s) or degrees, as in the paper. Lengths in bead diameters (``d``)
convert with the run's bead diameter, or with the paper's 0.1 cm bead in queries and sweeps, which
name runs rather than beads (as the CLI does).
"""

import math
import re

PAPER_DIAMETER_CM = 0.1

_NUMBER = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
_LENGTH_CM = {"": 1.0, "cm": 1.0, "mm": 0.1, "m": 100.0, "um": 1e-4}
_TIME_S = {"": 1.0, "s": 1.0, "ms": 1e-3, "us": 1e-6}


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
    return float(match.group(1)), match.group(2)


def length_cm(value, name, diameter_cm=PAPER_DIAMETER_CM):
    """A length in cm; accepts cm, mm, m, um and d (bead diameters)."""
    number, unit = _split(value, name)
    if unit == "d":
        return number * diameter_cm
    if unit not in _LENGTH_CM:
        raise UnitError(f"{name}: unknown length unit {unit!r} in {value!r} (cm, mm, m, um, d)")
    return number * _LENGTH_CM[unit]


def length_over_d(value, name, diameter_cm=PAPER_DIAMETER_CM):
    """A length in bead diameters (the plate gap ε/d): ``"1.10d"``, a plain ratio, or a length."""
    number, unit = _split(value, name)
    if unit in ("", "d"):
        return number
    return length_cm(value, name, diameter_cm) / diameter_cm


def time_s(value, name):
    number, unit = _split(value, name)
    if unit not in _TIME_S:
        raise UnitError(f"{name}: unknown time unit {unit!r} in {value!r} (s, ms, us)")
    return number * _TIME_S[unit]


def angle_deg(value, name):
    number, unit = _split(value, name)
    if unit not in ("", "deg"):
        raise UnitError(f"{name}: unknown angle unit {unit!r} in {value!r} (deg)")
    return number


def plain(value, name):
    number, unit = _split(value, name)
    if unit:
        raise UnitError(f"{name}: expected a plain number, got {value!r}")
    return number
