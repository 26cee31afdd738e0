"""The integration tests' main: unittest, then an exit code ctest understands. A file in which
any test was skipped exits 77 (ctest SKIP_RETURN_CODE), so a skip shows as "Skipped" with its
reason printed, never as "Passed"; a failure still exits 1.

In CI (CI=true: root, network namespaces, dpkg-dev, as .ci/run's machine has) a skip is a
failure, except for what such a machine cannot have: only the netem tests may skip there (the
kernel has no netem, or has it, and one of the two netem tests then has nothing to test)."""
import os
import sys
import unittest

SKIPS_ALLOWED_IN_CI = ("netem",)


def main():
    result = unittest.main(verbosity=2, exit=False).result
    if not result.wasSuccessful():
        sys.exit(1)
    if result.skipped:
        in_ci = os.environ.get("CI") == "true"
        refused = False
        for test, reason in result.skipped:
            allowed = not in_ci or any(word in reason for word in SKIPS_ALLOWED_IN_CI)
            print(f"SKIPPED {test.id()}: {reason}" + ("" if allowed else "  <- not allowed in CI (CI=true)"))
            refused |= not allowed
        sys.exit(1 if refused else 77)
    sys.exit(0)
