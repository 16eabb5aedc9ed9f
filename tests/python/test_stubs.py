import pathlib
import shutil
import subprocess
import sys

import pytest

import psofnn as pf

STUBS = pathlib.Path(__file__).resolve().parents[2] / "python" / "psofnn" / "_core"


def test_committed_stubs_match_the_built_module(tmp_path):
    if shutil.which("pybind11-stubgen") is None and subprocess.run(
        [sys.executable, "-c", "import pybind11_stubgen"], capture_output=True
    ).returncode != 0:
        pytest.fail("pybind11-stubgen is not installed: `make deps` installs it")
    subprocess.run(
        [sys.executable, "-m", "pybind11_stubgen", "psofnn._core", "-o", str(tmp_path), "--numpy-array-use-type-var"],
        check=True, capture_output=True,
    )
    for name in ("__init__.pyi", "benchmarks.pyi"):
        generated = (tmp_path / "psofnn" / "_core" / name).read_text()
        assert generated == (STUBS / name).read_text(), f"{name} is stale: run `make stubs`"


def test_stubs_cover_the_public_names():
    text = (STUBS / "__init__.pyi").read_text()
    for name in ("Robot", "FuzzyNeuralNetwork", "AdaptivePso", "ControlLoop", "Planner", "Plan"):
        assert f"class {name}" in text
    assert pf.Robot.__doc__ and pf.Planner.__doc__
