#!/usr/bin/env python3
"""Runs one command as one JUnit test case: junit_run.py XML SUITE CASE
[--timeout S] -- COMMAND...; writes XML (failure with the output's tail when
the command fails or times out) and exits with the command's status."""
import subprocess
import sys
import time
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr


def main(argv):
    if "--" not in argv or len(argv) < 5:
        print(__doc__, file=sys.stderr)
        return 2
    split = argv.index("--")
    xml, suite, case, *options = argv[1:split]
    command = argv[split + 1:]
    timeout = float(options[1]) if options[:1] == ["--timeout"] else None
    start = time.monotonic()
    try:
        proc = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              timeout=timeout)
        output, rc = proc.stdout.decode(errors="replace"), proc.returncode
        failure = None if rc == 0 else f"exit status {rc}"
    except subprocess.TimeoutExpired as err:
        output, rc = (err.stdout or b"").decode(errors="replace"), 124
        failure = f"timed out after {timeout} s"
    elapsed = time.monotonic() - start
    sys.stdout.write(output)
    tail = output[-4000:]
    body = (f'<failure message={quoteattr(failure)}>{escape(tail)}</failure>' if failure
            else f"<system-out>{escape(tail)}</system-out>")
    Path(xml).parent.mkdir(parents=True, exist_ok=True)
    Path(xml).write_text(
        f'<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<testsuite name={quoteattr(suite)} tests="1" errors="0" failures="{1 if failure else 0}" skipped="0" '
        f'time="{elapsed:.3f}">\n'
        f'  <testcase classname={quoteattr(suite)} name={quoteattr(case)} time="{elapsed:.3f}">'
        f"{body}</testcase>\n</testsuite>\n")
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv))
