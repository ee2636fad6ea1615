"""Helpers of the pytest plugin (:mod:`pytest_enps.plugin`), one concern per module."""
