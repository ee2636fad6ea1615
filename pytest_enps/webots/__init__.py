"""Webots projects of a model on a road, and a stand-in for Webots to check them with.

* :func:`~pytest_enps.webots.project.write_project` (``enps webots``): world, controller,
  model and binding.
* :class:`~pytest_enps.webots.runtime.EnpsController`: what the controller runs each step.
* :func:`~pytest_enps.webots.emulate.run_controller`: the controller, unchanged, on
  pytest-enps's 2D world through :mod:`~pytest_enps.webots.controller_api`.
"""

from __future__ import annotations

__all__: list[str] = []
