"""Top-level conftest: shared test configuration for the whole repository."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

ROOT = Path(__file__).parent
# ../shared is reference material beside the clone; tests that read it skip cleanly without it.
SHARED = Path(os.environ.get("ENPS_SHARED", ROOT.parent / "shared"))

# Hypothesis loads its built-in "ci" profile when CI is set (deterministic, no database);
# keep that and bound the example count so the suite stays fast.
settings.register_profile("repo-ci", parent=settings.get_profile("ci"), max_examples=50)
settings.register_profile("dev", max_examples=50, deadline=None)
settings.register_profile(
    "thorough", max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE", "repo-ci" if os.environ.get("CI") else "dev")
)


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The ``shared/`` reference folder; tests using it skip when it is absent."""
    if not SHARED.is_dir():
        pytest.skip(f"reference material not found at {SHARED}")
    return SHARED
