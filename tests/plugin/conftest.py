"""In-process pytester support (pre-imports, Hypothesis profile restore, the paper project)."""

from tests.inprocess import project, restore_hypothesis_profile  # noqa: F401
