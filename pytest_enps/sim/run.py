"""A finished episode: verdict, metrics and the recorded trace, with JSON and SBST exports."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.files import atomic_write

__all__ = ["EXECUTION_DATA_FIELDS", "OUTCOMES", "Run"]

FloatArray = NDArray[np.float64]

OUTCOMES = ("PASS", "FAIL", "ERROR", "INVALID")
"""The SBST tool competition's test outcome labels (sbst.md §3.2)."""

# SimulationDataRecordProperties order of the SBST pipeline (sbst.md §3.4).
EXECUTION_DATA_FIELDS = (
    "timer", "pos", "dir", "vel", "steering", "steering_input", "brake", "brake_input",
    "throttle", "throttle_input", "wheelspeed", "vel_kmh", "is_oob", "oob_counter",
    "max_oob_percentage", "oob_distance", "oob_percentage",
)  # fmt: skip

TRAJECTORY_COLUMNS = ("t", "x", "y", "theta", "gps_x", "gps_y")

_REPR_VERDICT = 80  # characters of the verdict a repr keeps (a description can be long)


@dataclass(frozen=True, eq=False, repr=False)
class Run:
    """One episode's result.  Arrays have one row per step (``steps + 1`` for poses: row 0 is
    the start).  ``progress`` is a fraction of the road length; distances are metres."""

    outcome: str
    description: str
    progress: float
    max_oob: float
    min_clearance: float
    max_lateral: float
    steps: int
    sim_time: float
    road_length: float
    road_width: float
    time_step: float
    seed: int
    poses: FloatArray  # (steps + 1, 3): x, y, theta
    gps: FloatArray  # (steps + 1, 2)
    lateral: FloatArray  # (steps + 1,) signed offset from the spine, left positive
    oob: FloatArray  # (steps + 1,) footprint fraction outside the road
    sensors: FloatArray  # (steps, 8) raw readings ps0…ps7 at each step
    wheels: FloatArray  # (steps, 2) commanded (clamped) wheel speeds, rad/s
    variables: dict[str, FloatArray] | None = field(default=None)

    @property
    def passed(self) -> bool:
        return self.outcome == "PASS"

    def __str__(self) -> str:
        return self.outcome if self.outcome == "PASS" else f"{self.outcome}: {self.description}"

    def __repr__(self) -> str:
        """The verdict and key figures on one short line: tracebacks and Hypothesis's
        explanations print runs, and the default repr would dump every array (megabytes)."""
        verdict = str(self)
        if len(verdict) > _REPR_VERDICT:
            verdict = verdict[: _REPR_VERDICT - 1] + "…"
        return (
            f"Run({verdict!r}, {self.steps} steps, progress {self.progress:.1%}, "
            f"max OOB {self.max_oob:.3g}, min clearance {self.min_clearance * 1000:.1f} mm, "
            f"max lateral {self.max_lateral * 1000:.1f} mm, {self.sim_time:.2f} s, "
            f"seed {self.seed})"
        )

    @property
    def trajectory(self) -> FloatArray:
        """(steps + 1, 6): t, x, y, theta, gps_x, gps_y."""
        t = np.arange(len(self.poses)) * self.time_step
        return np.column_stack([t, self.poses, self.gps])

    def to_dict(self, *, trace: bool = True) -> dict[str, Any]:
        data: dict[str, Any] = {
            "outcome": self.outcome,
            "description": self.description,
            "progress": self.progress,
            "max_oob": self.max_oob,
            "min_clearance": self.min_clearance,
            "max_lateral": self.max_lateral,
            "steps": self.steps,
            "sim_time": self.sim_time,
            "road_length": self.road_length,
            "road_width": self.road_width,
            "time_step": self.time_step,
            "seed": self.seed,
        }
        if trace:
            data["trajectory_columns"] = list(TRAJECTORY_COLUMNS)
            data["trajectory"] = _json_list(self.trajectory)
            data["sensors"] = _json_list(self.sensors)
            data["wheels"] = _json_list(self.wheels)  # null where an ERROR run had no speed
            data["lateral"] = _json_list(self.lateral)
            data["oob"] = _json_list(self.oob)
            if self.variables is not None:
                data["variables"] = {k: _json_list(v) for k, v in self.variables.items()}
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Run:
        """The run back from :meth:`to_dict` (with its trace): reports read shipped runs."""
        trajectory = _array(data["trajectory"], 6)
        return cls(
            outcome=str(data["outcome"]),
            description=str(data["description"]),
            progress=float(data["progress"]),
            max_oob=float(data["max_oob"]),
            min_clearance=_number(data["min_clearance"]),
            max_lateral=_number(data["max_lateral"]),
            steps=int(data["steps"]),
            sim_time=float(data["sim_time"]),
            road_length=float(data["road_length"]),
            road_width=float(data["road_width"]),
            time_step=float(data["time_step"]),
            seed=int(data["seed"]),
            poses=trajectory[:, 1:4],
            gps=trajectory[:, 4:6],
            lateral=_array(data["lateral"], 0),
            oob=_array(data["oob"], 0),
            sensors=_array(data["sensors"], 8),
            wheels=_array(data["wheels"], 2),
            variables=(
                {k: _array(v, 0) for k, v in data["variables"].items()}
                if data.get("variables") is not None
                else None
            ),
        )

    def to_json(self, path: str | Path | None = None, *, trace: bool = True) -> str:
        text = json.dumps(self.to_dict(trace=trace), allow_nan=False, default=_finite_or_none)
        if path is not None:
            atomic_write(path, text)
        return text

    def execution_data(self, oob_tolerance: float = 0.0) -> list[list[Any]]:
        """SBST-style records, one per pose, in :data:`EXECUTION_DATA_FIELDS` order."""
        records: list[list[Any]] = []
        theta = self.poses[:, 2]
        n = len(self.poses)
        v = np.zeros(n)
        omega = np.zeros(n)
        wheel = np.zeros(n)
        if n > 1:
            step = np.diff(self.poses[:, :2], axis=0)
            v[1:] = np.hypot(step[:, 0], step[:, 1]) / self.time_step
            omega[1:] = np.diff(np.unwrap(theta)) / self.time_step
            wheel[1:] = np.nan_to_num(self.wheels.mean(axis=1))
        counter = 0
        worst = 0.0
        was_oob = False
        for k in range(n):
            frac = float(self.oob[k])
            is_oob = frac > oob_tolerance if oob_tolerance > 0 else frac > 0.0
            counter += int(is_oob and not was_oob)
            was_oob = is_oob
            worst = max(worst, frac)
            c, s = float(np.cos(theta[k])), float(np.sin(theta[k]))
            records.append([
                k * self.time_step, [float(self.poses[k, 0]), float(self.poses[k, 1]), 0.0],
                [c, s, 0.0], [v[k] * c, v[k] * s, 0.0], float(omega[k]), float(omega[k]),
                0.0, 0.0, float(v[k]), float(v[k]), float(wheel[k]), float(v[k]) * 3.6,
                is_oob, counter, worst, self.road_width / 2 - abs(float(self.lateral[k])), frac,
            ])  # fmt: skip
        return records


def _json_list(array: np.ndarray) -> list[Any]:
    """``array.tolist()`` with nan/inf as null, so the JSON stays standard."""
    if np.isfinite(array).all():
        result: list[Any] = array.tolist()
        return result
    cleaned = array.astype(object)
    cleaned[~np.isfinite(array)] = None
    result_: list[Any] = cleaned.tolist()
    return result_


def _array(values: list[Any], columns: int) -> FloatArray:
    """JSON lists (null for nan) back to a float array; ``columns`` 0 for one dimension."""
    array = np.array(values, dtype=np.float64)  # None becomes nan
    if columns:
        array = array.reshape(-1, columns)
    return array


def _number(value: Any) -> float:
    return float("nan") if value is None else float(value)


def _finite_or_none(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot serialise {type(value).__name__}")
