"""A picture of a run (``enps drive --plot``): the road with the robot's path, its end and
where it failed, zoomed on the failure with the IR rays (the report's road figure), and a
scenario's obstacles.  (Formerly ``pytest_enps.sim.plot``: plotting sits above the simulator.)"""

from __future__ import annotations

from pathlib import Path

from pytest_enps.files import atomic_write
from pytest_enps.report.colours import model_colours
from pytest_enps.report.roadplot import road_figure
from pytest_enps.report.svg import svg_text
from pytest_enps.roads import Road
from pytest_enps.scenarios import Scenario
from pytest_enps.sim.run import Run

__all__ = ["write_svg"]


def write_svg(path: str | Path, road: Road | Scenario, run: Run, label: str = "run") -> None:
    """Draw ``run`` on ``road`` (or a scenario: its driven road and obstacles) into ``path``."""
    scenario = Scenario.of(road)
    runs = {label: run}
    figure = road_figure(scenario.driven_road, runs, model_colours(runs), title=str(run),
                         obstacles=scenario.solids())  # fmt: skip
    atomic_write(Path(path), svg_text(figure, label))
