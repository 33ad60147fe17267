"""Runs the pytest suite of the Python module pgm (ctest test python_pgm).

Fails, naming the Debian packages, when pytest or numpy is missing: both are
installed by scripts/setup.sh, so a missing one is an error, not a skip.
"""
import sys

missing = []
for name, package in (("pytest", "python3-pytest"), ("numpy", "python3-numpy")):
    try:
        __import__(name)
    except ImportError:
        missing.append(package)
if missing:
    sys.exit("python tests: missing " + ", ".join(missing) + " (install with scripts/setup.sh)")

import pytest  # noqa: E402

sys.exit(pytest.main(["-q", "-p", "no:cacheprovider"] + sys.argv[1:]))
