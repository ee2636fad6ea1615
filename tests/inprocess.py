"""Support for in-process pytester runs of the plugin, shared by ``tests/plugin`` and
``tests/report`` (their conftests import it).

pytester unloads the modules an inner run imported first, and NumPy/SciPy/matplotlib extension
modules cannot be loaded twice in one process (nor numba's lazily imported typing registries,
which it loads with the first compiled function), so everything the inner runs need is
imported here, once, in the outer process, and one compiled episode is run.  The same goes for
``concurrent.futures.process``: an inner run that unloads it leaves the next search's process
pool pickling a ``_process_worker`` that is no longer the module's own (PicklingError).
Inner runs also load Hypothesis profiles globally; the autouse fixture puts the outer one back
after each test.
"""

from __future__ import annotations

import concurrent.futures.process  # noqa: F401
from collections.abc import Iterator
from pathlib import Path

import matplotlib.backends.backend_agg
import matplotlib.backends.backend_svg  # noqa: F401
import numpy.fft  # noqa: F401
import pytest
import scipy.interpolate
import scipy.spatial  # noqa: F401
from hypothesis import settings

import pytest_enps.report.case
import pytest_enps.report.experiment
import pytest_enps.report.search
import pytest_enps.report.suite  # the package itself loads its parts lazily
import pytest_enps.roads
import pytest_enps.sim
import pytest_enps.sim.batch
import pytest_enps.strategies
from pytest_enps.sim.shapes import straight_spine, world_from_spine

__all__ = ["PROFILES", "project", "restore_hypothesis_profile"]

MODELS = Path(__file__).parents[1] / "models"

pytest_enps.sim.drive(world_from_spine(straight_spine(0.1)), MODELS / "m2.pep")

# Few examples keep inner runs short; "explicit" runs only @example inputs (the corpus).
PROFILES = """
from hypothesis import Phase, settings
settings.register_profile("few", max_examples=8, derandomize=True, database=None, deadline=None)
settings.register_profile("explicit", phases=[Phase.explicit], database=None)
"""


@pytest.fixture(autouse=True)
def restore_hypothesis_profile() -> Iterator[None]:
    outer = settings._current_profile  # type: ignore[attr-defined]
    yield
    settings.load_profile(outer)


@pytest.fixture
def project(pytester: pytest.Pytester) -> pytest.Pytester:
    """A pytester folder holding the paper's two models and the inner Hypothesis profiles."""
    for name in ("m1.pep", "m2.pep"):
        (pytester.path / name).write_text((MODELS / name).read_text())
    pytester.makeconftest(PROFILES)
    return pytester
