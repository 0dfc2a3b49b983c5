"""Shared by the command-line regression scripts: counts checks, prints 'N passed, N failed'."""
import sys


class Checks:
    def __init__(self):
        self.passed = self.failed = 0

    def __call__(self, label, cond, detail=""):
        if cond:
            self.passed += 1
        else:
            self.failed += 1
            print(f"FAIL {label}: {detail}")

    def finish(self):
        print(f"{self.passed} passed, {self.failed} failed")
        sys.exit(1 if self.failed else 0)
