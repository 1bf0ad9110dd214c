#!/usr/bin/env python3
"""Checks that the docs agree with the code.

scripts/check_docs.py [--root DIR]

1. Every relative link in README.md, docs/*.md and docs/*/*.md points to an
   existing file and, for .md targets, an existing heading anchor
   (scripts/check_doc_links.py).
2. Every statement of the robots' default inference method names the one
   config/robot/default.yaml selects (inference/method): "X by default",
   "the robots' default (X", "default: X", the ros.md parameter line
   "`inference/method` (string, X)", and no "not the robots' default"
   beside the default method's name.

Prints each disagreement as FILE:LINE: what, then a closing count; exits 1
when any is found, 2 when default.yaml names no method.
"""
import argparse
import glob
import os
import re
import subprocess
import sys

METHODS = ("occupancy", "robust", "calibrated", "unik", "lu", "nats")
# The names docs use for each method.
SPELLINGS = {"occupancy": ("occupancy",), "robust": ("robust",), "calibrated": ("calibrated",), "unik": ("unik", "ts-unik"), "lu": ("lu",), "nats": ("nats", "nats-ts")}


def default_method(root):
    path = os.path.join(root, "config", "robot", "default.yaml")
    in_inference = False
    for line in open(path, encoding="utf-8"):
        stripped = line.split("#", 1)[0].rstrip()
        if not stripped:
            continue
        if not line.startswith(" "):
            in_inference = stripped == "inference:"
            continue
        match = re.match(r"\s+method:\s*(\w+)", stripped)
        if in_inference and match:
            return match.group(1)
    return None


def method_named(word):
    word = word.lower().strip("`*_()")
    for method, names in SPELLINGS.items():
        if word in names:
            return method
    return None


# Each pattern's group 1 is the word a doc gives as the default method.
PATTERNS = [
    re.compile(r"(?i)\b([\w-]+)`? by default\b"),
    re.compile(r"(?i)the robots' default \((?:the )?`?([\w-]+)"),
    re.compile(r"(?i)`inference/method` \(string, `?([\w-]+)"),
    re.compile(r"(?i)default method[:,]? (?:is )?(?:the )?`?([\w-]+)"),
]
DENIAL = re.compile(r"(?i)(?:is )?not the robots' default")


def check_text(name, text, default):
    """Disagreements of one document with `default`: (line number, message)."""
    problems = []
    in_code = False
    lines = text.splitlines()
    for number, line in enumerate(lines, 1):
        if line.startswith("```"):
            in_code = not in_code
            continue
        if in_code:
            continue
        for pattern in PATTERNS:
            for match in pattern.finditer(line):
                stated = method_named(match.group(1))
                if stated is not None and stated != default:
                    problems.append((number, f"says the default method is {match.group(1)!r}, "
                                             f"config/robot/default.yaml selects {default!r}"))
        if DENIAL.search(line):
            # The paragraph the denial stands in.
            start = number - 1
            while start > 0 and lines[start - 1].strip():
                start -= 1
            end = number
            while end < len(lines) and lines[end].strip():
                end += 1
            paragraph = " ".join(lines[start:end]).lower()
            if any(spelling in re.findall(r"[\w-]+", paragraph) for spelling in SPELLINGS[default]):
                problems.append((number, f"says {default!r} is not the robots' default, "
                                         f"config/robot/default.yaml selects it"))
    return [(name, number, message) for number, message in problems]


def documents(root):
    return ["README.md"] + sorted(glob.glob("docs/*.md", root_dir=root)) + \
        sorted(glob.glob("docs/*/*.md", root_dir=root))


def main(argv):
    parser = argparse.ArgumentParser(description="Checks that the docs agree with the code (see the module text).")
    parser.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        help="the repository root (default: this script's)")
    args = parser.parse_args(argv)
    default = default_method(args.root)
    if default not in METHODS:
        print(f"check_docs: config/robot/default.yaml names no inference/method of {', '.join(METHODS)} "
              f"(found {default!r})", file=sys.stderr)
        return 2
    problems = []
    files = documents(args.root)
    for name in files:
        with open(os.path.join(args.root, name), encoding="utf-8") as f:
            problems += check_text(name, f.read(), default)
    for name, number, message in problems:
        print(f"{name}:{number}: {message}")
    print(f"default method {default!r}: {len(files)} files checked, {len(problems)} disagreements")
    links = subprocess.run([sys.executable, os.path.join(args.root, "scripts", "check_doc_links.py")])
    return 1 if problems or links.returncode != 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
