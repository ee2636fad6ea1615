from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pytest_enps.errors import EnpsBindingError, EnpsInputError
from pytest_enps.psystem import load
from pytest_enps.sim import Binding, World, drive, read_binding, read_weights
from pytest_enps.sim.bindings import AUTHORS_WEIGHTS


def test_default_binding_is_the_authors() -> None:
    binding = Binding()
    assert binding.sensors[0] == ("s1", "ps7")
    assert binding.sensors[3] == ("s4", "ps0")
    assert list(binding.sensor_columns) == [7, 6, 5, 0, 1, 2]
    readings = np.full(8, 67.19)
    readings[7] = 150.0
    assert list(binding.convert(readings)) == [0.04, 0, 0, 0, 0, 0]
    assert binding.enzymes_to_set(["ec1", "eds", "edd"]) == ["ec1"]


def test_weights_file_reader(tmp_path: Path) -> None:
    file = tmp_path / "w.txt"
    file.write_text("s1, s2\nweightLeft1, weightLeft2\nweightLeft1 = 6\ncruiseSpeed = 1.5")
    assert read_weights(file) == {"weightLeft1": 6.0, "cruiseSpeed": 1.5}
    file.write_text("weightLeft1 = six\n")
    with pytest.raises(EnpsBindingError, match=r"w\.txt:1: weightLeft1"):
        read_weights(file)


def test_authors_weights_file_matches_the_defaults(shared_dir: Path) -> None:
    assert read_weights(shared_dir / "reference/authors/Weights.txt") == AUTHORS_WEIGHTS


def test_toml_binding(tmp_path: Path) -> None:
    (tmp_path / "w.txt").write_text("cruiseSpeed = 2\n")
    file = tmp_path / "b.toml"
    file.write_text(
        'conversion = "proximity"\nweights = "w.txt"\n'
        '[sensors]\nfront = "ps0"\n[motors]\nleft = "L"\nright = "R"\n'
        "[constants]\ngain = 3\n[enzymes]\nvalue = 50\nexclude = []\n"
    )
    binding = read_binding(file)
    assert binding.sensors == (("front", "ps0"),)
    assert binding.conversion == "proximity"
    assert (binding.left, binding.right) == ("L", "R")
    assert binding.constants["cruiseSpeed"] == 2.0
    assert binding.constants["gain"] == 3.0
    assert binding.enzyme_value == 50.0
    assert binding.excluded_enzymes == frozenset()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('conversion = "volts"', "conversion 'volts'"),
        ('[sensors]\ns1 = "ps9"', "unknown sensor 'ps9'"),
        ("speed = 1", "unknown key 'speed'"),
        ("[sensors", "b.toml"),
    ],
)
def test_bad_toml_bindings(tmp_path: Path, text: str, message: str) -> None:
    file = tmp_path / "b.toml"
    file.write_text(text)
    with pytest.raises(EnpsInputError, match=message):
        read_binding(file)


def test_binding_naming_a_missing_variable_names_both(
    tmp_path: Path, straight: World, m1: Path
) -> None:
    file = tmp_path / "b.toml"
    file.write_text('[sensors]\nleftEye = "ps7"\n')
    with pytest.raises(EnpsBindingError, match=r"b\.toml: names variable 'leftEye'.*m1\.pep"):
        drive(straight, load(m1), binding=read_binding(file))
