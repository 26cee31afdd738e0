"""The integration tests' main: unittest, then an exit code ctest understands. A file in which
any test was skipped exits 77 (ctest SKIP_RETURN_CODE), so a skip shows as "Skipped" with its
reason printed, never as "Passed"; a failure still exits 1."""
import sys
import unittest


def main():
    result = unittest.main(verbosity=2, exit=False).result
    if not result.wasSuccessful():
        sys.exit(1)
    if result.skipped:
        for test, reason in result.skipped:
            print(f"SKIPPED {test.id()}: {reason}")
        sys.exit(77)
    sys.exit(0)
