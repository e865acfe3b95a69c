"""Shared pytest setup: headless plotting, reproducible property tests, scenario helpers,
and a cache folder of the session's own (tests never write to the user's cache)."""

import os
import tempfile

import matplotlib

matplotlib.use("Agg")

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

# Property tests draw the same examples on every run, so that CI is reproducible; run
# `pytest --hypothesis-profile=explore` to search new examples (and keep the ones it finds).
settings.register_profile("default", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile("default")

REPO = Path(__file__).resolve().parents[1]

# Set before any test builds a diagram (and inherited by the worker processes it starts):
# the joint references the tests compute are cached for this session only.
_SESSION_CACHE = tempfile.TemporaryDirectory(prefix="nsimp_drake_test_cache_")
os.environ["NSIMP_DRAKE_CACHE_DIR"] = _SESSION_CACHE.name


@pytest.fixture
def diagrams_dir() -> Path:
    """The repository's diagrams/ folder."""
    return REPO / "diagrams"
