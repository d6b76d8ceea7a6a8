#!/usr/bin/env python3
"""expect_failure.py PATTERN COMMAND...: passes (exit 0) only when COMMAND exits
non-zero AND its output matches PATTERN, so a check that prints the violation
but still exits 0 is caught (ctest's PASS_REGULAR_EXPRESSION ignores the exit code)."""
import re
import subprocess
import sys

pattern, command = sys.argv[1], sys.argv[2:]
run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
sys.stdout.write(run.stdout)
if run.returncode == 0:
    sys.exit("expect_failure: the command exited 0")
if not re.search(pattern, run.stdout):
    sys.exit(f"expect_failure: no output matches {pattern!r}")
