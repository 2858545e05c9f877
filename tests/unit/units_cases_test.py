"""The Python client's units parser on the cases the CLI's parser passes too
(tests/unit/units_cases.json; the grammar is units/units.json, read by both)."""

import json
import os
import sys
import unittest

from siloflow import units

CASES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "units_cases.json")
DIAMETER_CM = 0.1  # lengths in d are checked as diameters, as the C++ test does


def parse(kind, text):
    """(value, in_diameters) as the C++ parser gives them."""
    if kind == "length":
        number, unit = units._split(text, "x")
        in_diameters = unit == units._IN_DIAMETERS
        cm = units.length_cm(text, "x", DIAMETER_CM)
        return (cm / DIAMETER_CM if in_diameters else cm), in_diameters
    reader = {"time": units.time_s, "angle": units.angle_deg, "number": units.plain}[kind]
    return reader(text, "x"), False


class SharedUnitCases(unittest.TestCase):
    def test_every_case(self):
        with open(CASES) as f:
            cases = json.load(f)["cases"]
        self.assertGreater(len(cases), 20)
        for case in cases:
            with self.subTest(kind=case["kind"], text=case["text"]):
                if case.get("error"):
                    with self.assertRaises(units.UnitError):
                        parse(case["kind"], case["text"])
                    continue
                value, in_diameters = parse(case["kind"], case["text"])
                # The same decimal text through float() and from_chars: equal to 1 ulp or so.
                self.assertAlmostEqual(value, case["value"], delta=1e-12 * max(1, abs(value)))
                self.assertEqual(in_diameters, case.get("in_diameters", False))


if __name__ == "__main__":
    result = unittest.main(exit=False, verbosity=2).result
    sys.exit(0 if result.wasSuccessful() else 1)
