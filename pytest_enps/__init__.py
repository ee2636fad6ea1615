"""pytest-enps: property-based and search-based testing of ENPS robot controllers."""

from pytest_enps.errors import EnpsError

__all__ = ["EnpsError", "__version__"]

__version__ = "0.1.0"
