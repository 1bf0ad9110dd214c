#!/usr/bin/env python3
"""cmake/tests.cmake runs the field test cases in groups (unik_field_group):
every test method of FieldTest and FieldTestRos (test_field_test.py) is in
exactly one group of its class, and every grouped name is a real case, so
no case silently stops running when one is added or renamed."""
import ast
import re
import unittest
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def defined_cases():
    """{class: [test method names]} of test_field_test.py, read from its source."""
    tree = ast.parse((ROOT / "test" / "lcm" / "test_field_test.py").read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in ("FieldTest", "FieldTestRos"):
            out[node.name] = [f.name[len("test_"):] for f in node.body
                              if isinstance(f, ast.FunctionDef) and f.name.startswith("test_")]
    return out


def grouped_cases():
    """[(group, class, case)] of the unik_field_group calls in cmake/tests.cmake."""
    text = (ROOT / "cmake" / "tests.cmake").read_text()
    out = []
    for match in re.finditer(r"^unik_field_group\(([^)]*)\)", text, flags=re.M | re.S):
        words = match.group(1).split()
        out += [(words[0], words[1], case) for case in words[2:]]
    return out


class FieldGroups(unittest.TestCase):
    def test_every_case_is_in_exactly_one_group(self):
        defined = defined_cases()
        self.assertEqual(set(defined), {"FieldTest", "FieldTestRos"})
        grouped = grouped_cases()
        self.assertGreater(len(grouped), 0, "no unik_field_group in cmake/tests.cmake")
        counts = Counter((cls, case) for _, cls, case in grouped)
        for cls, cases in defined.items():
            for case in cases:
                self.assertEqual(counts[(cls, case)], 1, f"{cls}.test_{case} is in {counts[(cls, case)]} groups")
        known = {(cls, case) for cls, cases in defined.items() for case in cases}
        for group, cls, case in grouped:
            self.assertIn((cls, case), known, f"group {group} names {cls}.test_{case}, which does not exist")


if __name__ == "__main__":
    unittest.main()
