"""Shared fixtures of the Python tests: the shared data and the CLI binaries."""

import os
import pathlib

import pytest


def _env_path(name):
    value = os.environ.get(name)
    if not value:
        raise RuntimeError(f"{name} is not set; run the tests through ctest (make test)")
    return pathlib.Path(value)


@pytest.fixture(scope="session")
def shared_data():
    """../shared/data; the tests need it (make test runs beside it)."""
    path = _env_path("SQGRASP_SHARED_DATA_DIR")
    if not path.is_dir():
        pytest.skip(f"shared data not found at {path}")
    return path


@pytest.fixture(scope="session")
def bin_dir():
    return _env_path("SQGRASP_BIN_DIR")


@pytest.fixture(scope="session")
def source_dir():
    return _env_path("SQGRASP_SOURCE_DIR")
