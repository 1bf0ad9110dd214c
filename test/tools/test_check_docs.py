#!/usr/bin/env python3
"""scripts/check_docs.py: statements of the robots' default method that
disagree with config/robot/default.yaml are found (each pattern, both ways),
agreeing ones pass, code blocks are skipped, and the real tree agrees."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import check_docs  # noqa: E402


def lines_flagged(text, default):
    return [number for _, number, _ in check_docs.check_text("doc.md", text, default)]


class DefaultMethodStatements(unittest.TestCase):
    def test_each_pattern_flags_another_method_and_passes_the_default(self):
        statements = [
            "3. `estimator_node` integrates it ({} by default; the others on request).",
            "Measured with the robots' default ({}), 2026-12-17.",
            "- `inference/method` (string, {}): `occupancy`, `unik`, `lu` or `nats`.",
            "The default method: {} with its Thompson planner.",
        ]
        for statement in statements:
            with self.subTest(statement=statement):
                self.assertEqual(lines_flagged(statement.format("occupancy"), "occupancy"), [])
                self.assertEqual(lines_flagged(statement.format("UnIK"), "occupancy"), [1])
                self.assertEqual(lines_flagged(statement.format("occupancy"), "unik"), [1])
                self.assertEqual(lines_flagged(statement.format("TS-UnIK"), "unik"), [])

    def test_a_denial_beside_the_default_methods_name_is_flagged(self):
        # The README once said this of the occupancy filter while default.yaml selected it.
        text = ("intro\n\nBeyond the paper, `--inference occupancy` needs fewer measurements;\n"
                "it is not the robots' default (see the demo).\n\nnext paragraph\n")
        self.assertEqual(lines_flagged(text, "occupancy"), [4])
        self.assertEqual(lines_flagged(text, "unik"), [])

    def test_code_blocks_are_not_statements(self):
        self.assertEqual(lines_flagged("```\nunik by default\n```\n", "occupancy"), [])

    def test_the_default_is_read_from_the_inference_group(self):
        folder = tempfile.mkdtemp()
        try:
            os.makedirs(os.path.join(folder, "config", "robot"))
            with open(os.path.join(folder, "config", "robot", "default.yaml"), "w") as f:
                f.write("planner:\n  method: ignored\ninference:\n  method: lu   # comment\n  unik:\n    x: 1\n")
            self.assertEqual(check_docs.default_method(folder), "lu")
        finally:
            shutil.rmtree(folder)


class TheRealTree(unittest.TestCase):
    def test_every_doc_agrees_with_default_yaml_and_every_link_resolves(self):
        proc = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "check_docs.py")],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(proc.returncode, 0, proc.stdout)
        self.assertIn("0 disagreements", proc.stdout)
        self.assertIn(", 0 broken", proc.stdout)


if __name__ == "__main__":
    unittest.main()
