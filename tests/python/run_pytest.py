"""Runs pytest on this folder's tests for ctest: exit 77 (ctest SKIP_RETURN_CODE) when every test
was skipped, so that a suite that could not run shows as SKIPPED, never as passed.

Usage: python3 tests/python/run_pytest.py [pytest arguments...]
"""

import sys

try:
    import pytest
except ImportError:
    print("pytest is not installed (python3-pytest: bash tools/setup.sh)")
    sys.exit(77)


class Outcomes:
    def __init__(self):
        self.passed = self.skipped = 0

    def pytest_runtest_logreport(self, report):
        if report.when == "call" and report.passed:
            self.passed += 1
        elif report.skipped:
            self.skipped += 1

    def pytest_collectreport(self, report):
        if report.skipped:  # a module skipped as a whole (pytest.skip(allow_module_level=True))
            self.skipped += 1


if __name__ == "__main__":
    outcomes = Outcomes()
    status = pytest.main(["-p", "no:cacheprovider", *sys.argv[1:]], plugins=[outcomes])
    # 5: no test collected, which is what a module skipped as a whole leaves.
    if status in (0, 5) and outcomes.passed == 0 and outcomes.skipped > 0:
        sys.exit(77)
    sys.exit(int(status))
