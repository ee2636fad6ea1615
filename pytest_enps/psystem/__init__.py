"""Enzymatic numerical P systems: PeP's ``.pep`` language, checked models, fast engines."""

from pytest_enps.psystem.loader import load, loads
from pytest_enps.psystem.model import Model

__all__ = ["Model", "load", "loads"]
