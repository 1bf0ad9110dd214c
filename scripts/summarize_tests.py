#!/usr/bin/env python3
"""Counts test cases in the JUnit XML files under a results folder and the
ctest log, prints the closing 'N passed, N failed, N skipped' line, and exits
non-zero when anything failed or no test ran."""
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path


def count_xml(folder):
    passed = failed = skipped = 0
    failures = []
    for path in sorted(Path(folder).rglob("*.xml")):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as err:
            failed += 1
            failures.append(f"{path.name}: unreadable result file ({err})")
            continue
        for case in root.iter("testcase"):
            name = f"{case.get('classname', '')}.{case.get('name', '')}"
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                failures.append(f"{path.name}: {name}")
            elif case.find("skipped") is not None or case.get("status") == "notrun":
                skipped += 1
            else:
                passed += 1
    return passed, failed, skipped, failures


def ctest_failures(log_path):
    """ctest tests that failed, from its 'The following tests FAILED' list."""
    failed = []
    try:
        text = Path(log_path).read_text(errors="replace")
    except OSError:
        return failed
    if "The following tests FAILED:" in text:
        block = text.split("The following tests FAILED:", 1)[1]
        for line in block.splitlines()[1:]:
            match = re.match(r"\s*\d+\s*-\s*(\S+)", line)
            if not match:
                break
            failed.append(match.group(1))
    return failed


def main():
    folder, log = sys.argv[1], sys.argv[2]
    passed, failed, skipped, failures = count_xml(folder)
    broken = ctest_failures(log)
    # A ctest entry that failed without any failing case in its XML (crash,
    # timeout, missing results) still counts as one failure.
    listed = " ".join(failures)
    for test in broken:
        key = test.replace("_ctest_unik_search_", "").replace("_run_tests_unik_search_", "")
        if key.split("_", 1)[-1] not in listed:
            failed += 1
            failures.append(f"ctest: {test}")
    for f in failures:
        print(f"FAILED: {f}")
    line = f"{passed} passed, {failed} failed"
    if skipped:
        line += f", {skipped} skipped"
    print(line)
    sys.exit(0 if failed == 0 and passed > 0 else 1)


if __name__ == "__main__":
    main()
