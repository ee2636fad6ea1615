"""Plugin tests run pytest in-process (pytester), which unloads modules first imported by the
inner run; NumPy/SciPy extension modules cannot be loaded twice in one process, so everything
the inner runs need is imported here, once, in the outer process."""

from collections.abc import Iterator

import matplotlib.backends.backend_agg
import matplotlib.backends.backend_svg  # noqa: F401
import numpy.fft  # noqa: F401
import pytest
import scipy.interpolate
import scipy.spatial  # noqa: F401
from hypothesis import settings

import pytest_enps.report
import pytest_enps.roads
import pytest_enps.sim
import pytest_enps.sim.batch
import pytest_enps.strategies  # noqa: F401


@pytest.fixture(autouse=True)
def _restore_hypothesis_profile() -> Iterator[None]:
    """In-process runs load Hypothesis profiles globally: put the outer one back after each."""
    outer = settings._current_profile  # type: ignore[attr-defined]
    yield
    settings.load_profile(outer)
