"""A campaign's roads read back and driven again as the campaign judged them: the search
report's counterexample pages and the closest call of a green run both need them."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pytest_enps.errors import EnpsError, EnpsInputError
from pytest_enps.roads import Road

__all__ = ["campaign_road", "drive_like_campaign", "sim_seed"]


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


def sim_seed(path: Path, document: dict[str, Any]) -> int:
    """The simulator seed a test or counterexample document records (0 when it has none)."""
    seed = document.get("sim_seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise EnpsInputError(f"{path}: 'sim_seed' should be a whole number ≥ 0, got {seed!r}")
    return seed


def drive_like_campaign(road: Road, model: Path, seed: int, settings: Mapping[str, Any]) -> Any:
    """``road`` driven with ``model`` as the campaign judged (binding, weights, tolerance,
    noise), recording P-system variables."""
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
