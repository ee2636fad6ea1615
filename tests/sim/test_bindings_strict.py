"""Binding TOML and Weights.txt files are read strictly: one type per value, plain numbers,
no unknown keys, wiring that can drive a robot, and a weights file that is one."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from pytest_enps.errors import EnpsBindingError
from pytest_enps.psystem import load
from pytest_enps.sim import Binding, read_binding, read_weights
from pytest_enps.sim.bindings import AUTHORS_WEIGHTS


def _binding_refusal(tmp_path: Path, data: bytes | str) -> str:
    file = tmp_path / "b.toml"
    file.write_bytes(data if isinstance(data, bytes) else data.encode())
    with pytest.raises(EnpsBindingError) as caught:
        read_binding(file)
    line = caught.value.one_line
    assert "\n" not in line
    assert "b.toml" in line
    assert len(line) < 300
    return line


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (b'conversion = "\xff"', "b.toml: not a UTF-8 text file (byte 14"),
        (b"x = " + b"[" * 1000 + b"]" * 1000, "b.toml: TOML nests too deep"),
        ('[enzymes]\nexclude = "ew"', "enzymes.exclude must be a list"),
        ("[enzymes]\nexclude = [1]", "enzymes.exclude must be a string, not an integer"),
        ("[constants]\ncruiseSpeed = true", "cruiseSpeed must be a number, not a boolean"),
        ('[constants]\ncruiseSpeed = " 5"', "cruiseSpeed must be a number, not a string"),
        ("[constants]\ncruiseSpeed = 1_0", "b.toml:2:15: not a plain decimal number"),
        ("[constants]\ncruiseSpeed = 0x10", "b.toml:2:15: not a plain decimal number"),
        ("[constants]\ncruiseSpeed = inf", "cruiseSpeed = inf is not a finite number"),
        ("[constants]\ncruiseSpeed = 1e301", "is not a finite number of sane size"),
        ("[enzymes]\nvalue = false", "enzymes.value must be a number, not a boolean"),
        ('[motors]\nleft = "lw"\nright = "rw"\nmiddle = "x"', "unknown key 'middle' in [motors]"),
        ("[enzymes]\nvalu = 3", "unknown key 'valu' in [enzymes]"),
        ("conversion = 1", "conversion must be a string, not an integer"),
        ("weights = 5", "weights must be a string"),
        ("motors = 5", "[motors] must be a table, not an integer"),
        ("[sensors]\ns1 = 7", "sensors.s1 must be a string"),
        ("[sensors]\n", "no sensor is bound"),
        ('[motors]\nleft = "lw"\nright = "lw"', "both motors are bound to 'lw'"),
        ('[motors]\nleft = "s1"', "the left motor reads 's1', which a sensor writes"),
        ('[motors]\nright = "ps0"', "the right motor is bound to the sensor 'ps0'"),
        ("[constants\n", "b.toml:1:11: invalid TOML: Expected ']'"),
    ],
)
def test_bad_bindings_are_one_line(tmp_path: Path, text: bytes | str, message: str) -> None:
    assert message in _binding_refusal(tmp_path, text)


def test_numbers_inside_strings_and_comments_are_not_numbers(tmp_path: Path) -> None:
    file = tmp_path / "b.toml"
    file.write_text(
        '# 1_0 and 0x10 here are words\n[sensors] # 1_000\ns1 = "ps7"\n'
        '[constants]\ncruiseSpeed = 1.5 # 0x1F\n[enzymes]\nexclude = ["e_1_0"]\n'
    )
    binding = read_binding(file)
    assert binding.constants["cruiseSpeed"] == 1.5
    assert binding.excluded_enzymes == frozenset({"e_1_0"})


def test_a_motor_or_sensor_on_an_enzyme_is_refused_against_the_model(m1: Path) -> None:
    model = load(m1)
    Binding().check(model.variable_names, model.enzyme_names, "m1")  # the authors' wiring
    for binding, what in (
        (Binding(left="ec1"), "the left motor is bound to 'ec1', an enzyme"),
        (Binding(sensors=(("ec2", "ps0"),)), "sensor ps0 is bound to 'ec2', an enzyme"),
    ):
        with pytest.raises(EnpsBindingError, match=what):
            binding.check(model.variable_names, model.enzyme_names, "m1")


def _weights_refusal(tmp_path: Path, text: str) -> str:
    file = tmp_path / "w.txt"
    file.write_text(text)
    with pytest.raises(EnpsBindingError) as caught:
        read_weights(file)
    line = caught.value.one_line
    assert "\n" not in line
    assert "w.txt" in line
    return line


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("cruiseSpeed = 0_5\n", "w.txt:1: cruiseSpeed = '0_5': not a plain decimal number"),
        ("x = \u0663\n", "not a plain decimal number"),
        ("x = \uff15\n", "not a plain decimal number"),
        ("x = nan\n", "not a plain decimal number"),
        ("x = 1e999\n", "beyond the float range"),
        ("a = 1\nb = 2\na = 3\n", "w.txt:3: a is given twice (first on line 1)"),
        ("root:x:0:0:root:/root:/bin/bash\n", "is neither `name = value` nor a list of names"),
        ("2x = 1\n", "'2x' is not a variable name"),
    ],
)
def test_bad_weights_are_one_line(tmp_path: Path, text: str, message: str) -> None:
    assert message in _weights_refusal(tmp_path, text)


def test_weights_pointing_at_a_system_file_are_refused(tmp_path: Path) -> None:
    if not Path("/etc/passwd").is_file():
        pytest.skip("no /etc/passwd here")
    with pytest.raises(EnpsBindingError, match=r"/etc/passwd:1: .* is neither"):
        read_binding(_write(tmp_path / "b.toml", 'weights = "/etc/passwd"\n'))


def test_weights_read_comments_crlf_bom_and_spacing(tmp_path: Path) -> None:
    file = _write(tmp_path / "w.txt", "\ufeffs1, s2\r\n# gains\r\nx =  5 \r\ny=-0.5 # left\r\n")
    assert read_weights(file) == {"x": 5.0, "y": -0.5}


def test_the_authors_files_still_load(shared_dir: Path) -> None:
    authors = shared_dir / "reference/authors"
    assert read_weights(authors / "Weights.txt") == AUTHORS_WEIGHTS
    for number in (1, 2, 3, 4):
        model = load(authors / f"Model {number}.pep")
        Binding().with_weights(authors / "Weights.txt").check(
            model.variable_names, model.enzyme_names, str(model.path)
        )


@pytest.mark.skipif(sys.platform == "win32", reason="FIFOs")
def test_a_fifo_binding_is_refused_without_blocking(tmp_path: Path) -> None:
    import os

    os.mkfifo(tmp_path / "b.toml")
    with pytest.raises(EnpsBindingError, match="named pipe"):
        read_binding(tmp_path / "b.toml")


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
