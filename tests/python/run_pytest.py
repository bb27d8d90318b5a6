"""ctest's entry to the Python module's tests: pytest on tests/python, or a
skip (exit code 77, SKIP_RETURN_CODE in tests/python/CMakeLists.txt) when
pytest or numpy is not installed (Debian: python3-pytest, python3-numpy)."""
import os
import sys

for needed, package in (("pytest", "python3-pytest"), ("numpy", "python3-numpy")):
    try:
        __import__(needed)
    except ImportError:
        print(f"python tests skipped: {needed} is not installed ({package})")
        sys.exit(77)

import pytest  # noqa: E402

sys.exit(pytest.main([os.path.dirname(os.path.abspath(__file__)), "-q",
                      "-p", "no:cacheprovider", *sys.argv[1:]]))
