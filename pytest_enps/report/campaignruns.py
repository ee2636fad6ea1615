"""A campaign's roads read back and driven again as the campaign judged them: the search
report's counterexample pages and the closest call of a green run both need them."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsError, EnpsInputError
from pytest_enps.roads import Road

__all__ = [
    "campaign_road",
    "campaign_scenario",
    "drive_like_campaign",
    "scenario_summary",
    "sim_seed",
]


def campaign_road(path: Path, document: Any) -> Road:
    """The road of a test or counterexample document; errors name the file."""
    from pytest_enps.search.shrink import road_of_document

    if not isinstance(document, dict):
        raise EnpsInputError(f"{path}: not a road document (a JSON object)")
    try:
        return road_of_document(document)
    except EnpsError as error:
        raise EnpsInputError(f"{path}: {str(error).splitlines()[0]}") from None
    except (ValueError, TypeError, KeyError) as error:  # genes of the wrong shape or type
        raise EnpsInputError(f"{path}: not a road ({error})") from None


def campaign_scenario(path: Path, document: Any) -> Any:
    """The scenario of a test or counterexample document: its road (as :func:`campaign_road`
    reads it) with the obstacles and perturbations of its SBST extension field, if any."""
    from pytest_enps.roads.formats.sbst import EXTENSION
    from pytest_enps.scenarios import Scenario
    from pytest_enps.scenarios.io import scenario_of_document

    road = campaign_road(path, document)
    if EXTENSION not in document:
        return Scenario.of(road)
    return scenario_of_document(path, document).with_road(road)


def scenario_summary(scenario: Any) -> str:
    """``"2 obstacles (box at 40 %, 12 mm left; ...); left_gain=0.61 ×"``: what a scenario adds
    to its road, in words ("" for a plain road)."""
    from pytest_enps.scenarios import Cylinder

    parts = []
    if scenario.obstacles:
        placed = "; ".join(
            f"{'cylinder' if isinstance(ob, Cylinder) else 'box'} at {100 * ob.at:.0f} %, "
            f"{abs(ob.offset) * 1000:.0f} mm {'left' if ob.offset >= 0 else 'right'}"
            for ob in scenario.obstacles
        )
        count = len(scenario.obstacles)
        parts.append(f"{count} obstacle{'s' * (count != 1)} ({placed})")
    changed = scenario.perturbations.changed()
    if changed:
        parts.append(", ".join(_with_unit(k, v) for k, v in changed.items()))
    return "; ".join(parts)


def _with_unit(name: str, value: object) -> str:
    """``"start_offset=-0.022 m"``: a perturbation in the case page's units."""
    from pytest_enps.report.scenario import PERTURBATION_UNITS

    if not isinstance(value, float):
        return f"{name}={value}"
    unit = PERTURBATION_UNITS[name][0]
    return f"{name}={value:g} {unit}".rstrip()


def sim_seed(path: Path, document: dict[str, Any]) -> int:
    """The simulator seed a test or counterexample document records (0 when it has none)."""
    seed = document.get("sim_seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise EnpsInputError(f"{path}: 'sim_seed' should be a whole number ≥ 0, got {seed!r}")
    return seed


def drive_like_campaign(road: Any, model: Path, seed: int, settings: Mapping[str, Any]) -> Any:
    """``road`` (a road or scenario) driven with ``model`` as the campaign judged (binding,
    weights, tolerance, noise), recording P-system variables."""
    from pytest_enps.sim import Binding, Limits, drive, read_binding

    binding = read_binding(settings["binding_path"]) if settings.get("binding_path") else None
    if settings.get("weights_path"):
        binding = (binding or Binding()).with_weights(settings["weights_path"])
    limits = Limits(
        oob_tolerance=float(settings.get("oob_tolerance", 0.0)),
        noise=bool(settings.get("noise", True)),
        record_variables=True,
    )
    return drive(road, model, binding=binding, seed=seed, limits=limits)
