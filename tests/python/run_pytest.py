"""Runs one pytest file of the Python module's tests (ctest calls this with Debian's python3).
Exits 77 (ctest: skipped) with a message when numpy or pytest is not installed."""
import importlib.util
import sys

missing = [m for m in ("numpy", "pytest") if importlib.util.find_spec(m) is None]
if missing:
    print("SKIPPED: %s lacks %s (Debian packages python3-numpy, python3-pytest)" %
          (sys.executable, ", ".join(missing)))
    sys.exit(77)

import pytest  # noqa: E402

sys.exit(pytest.main(["-q", "-rs", "-p", "no:cacheprovider"] + sys.argv[1:]))
