# The Python tests run against the built module (PYTHONPATH=BUILD/python) and
# the built CLI (SEABED_BINARY); ctest sets both (tests/python/CMakeLists.txt).
import os
import pathlib

import pytest

ROOT = pathlib.Path(os.environ.get("SEABED_SOURCE_ROOT", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def root():
    return ROOT


@pytest.fixture
def seabed_binary():
    binary = os.environ.get("SEABED_BINARY")
    if not binary:
        pytest.fail("SEABED_BINARY is not set: run the Python tests through ctest (python.pytest)")
    return binary
