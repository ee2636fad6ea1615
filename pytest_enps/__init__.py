"""pytest-enps: property-based and search-based testing of ENPS robot controllers.

An E-puck drives along a road with a controller written as an enzymatic numerical P system
(a ``.pep`` file, PeP's format); pytest-enps judges each run (the robot keeps the lane and
reaches the end) and hunts roads the controller fails on.

Where to start:

* pytest: ``python -m pytest --enps-model models/m2.pep`` runs the built-in lane-keeping
  suite; ``pytest --help`` lists the ``--enps-*`` options.  Fixtures for your own tests:
  ``drive`` (``drive(road)`` returns a :class:`pytest_enps.sim.Run`), ``enps_model`` (the
  model under test), ``enps_settings``.
* :mod:`pytest_enps.testing`: assertions for a run (``assert_keeps_lane``,
  ``assert_reaches_end``, ``assert_min_clearance``, ``assert_max_time``,
  ``assert_no_error``), ``describe(run)`` for your own messages, ``@search_roads`` to hunt
  roads that break a property.
* :mod:`pytest_enps.strategies`: Hypothesis strategies of valid roads (``roads()``,
  ``kappa_roads()``) and genomes.
* The ``enps`` command (``enps --help``): drive, search, shrink, report, experiment, roads,
  Webots projects.
* Below them: :mod:`pytest_enps.psystem` (the ``.pep`` engine), :mod:`pytest_enps.roads`,
  :mod:`pytest_enps.sim` (``drive(road, model)``), :mod:`pytest_enps.search`,
  :mod:`pytest_enps.report`, :mod:`pytest_enps.webots`.
"""

from pytest_enps.errors import EnpsError

__all__ = ["EnpsError", "__version__"]

__version__ = "0.1.0"
