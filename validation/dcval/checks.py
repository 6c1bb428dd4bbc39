"""Asserted checks: each is printed, counted, and the counts end up in the
result line tests/summarize.sh reads ("<suite> <passed> <failed> 0")."""

from __future__ import annotations

import os
import sys


class Tally:
    def __init__(self, suite: str):
        self.suite = suite
        self.passed = 0
        self.failed = 0

    def check(self, ok: bool, message: str) -> bool:
        if ok:
            self.passed += 1
            print(f"  pass  {message}")
        else:
            self.failed += 1
            print(f"  FAIL  {message}", file=sys.stderr)
            sys.stderr.flush()
        sys.stdout.flush()
        return ok

    def error(self, message: str) -> None:
        """A failure that is not a comparison (a renderer crashed, a tool is missing)."""
        self.failed += 1
        print(f"  FAIL  {message}", file=sys.stderr)

    def summary(self) -> str:
        return f"{self.suite}: {self.passed} passed, {self.failed} failed"

    def write_result(self, path: str | None) -> None:
        if not path:
            return
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, "w") as f:
            f.write(f"{self.suite} {self.passed} {self.failed} 0\n")
