"""A wheel that works: models/ ships inside the package, and no subpackage is left out.

The full check (install the wheel and a plain `pip install .` in fresh venvs, run a
scenario outside the checkout) is `.ci/check_install`, which CI runs; it needs minutes.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

from nsimp_drake.arms.model_file import MODELS_DIR

REPO = Path(__file__).resolve().parents[1]


def _packages() -> list[str]:
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    return config["packages"]


def test_every_subpackage_is_listed_for_the_wheel():
    on_disk = {".".join(p.parent.relative_to(REPO).parts)
               for p in (REPO / "nsimp_drake").rglob("__init__.py")}
    assert set(_packages()) == on_disk | {"nsimp_drake.models"}


def test_models_are_found_through_the_package():
    assert MODELS_DIR.resolve() == (REPO / "models").resolve()  # an editable install
    assert (MODELS_DIR / "package.xml").is_file()


def test_the_wheel_holds_the_models_and_every_module(tmp_path):
    source = tmp_path / "source"  # a copy, so that setuptools' build/ stays out of the checkout
    source.mkdir()
    for name in ("nsimp_drake", "models"):
        shutil.copytree(REPO / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path),
                    str(source)], check=True, capture_output=True, timeout=300)
    (wheel,) = tmp_path.glob("nsimp_drake-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    models = {f"nsimp_drake/models/{p.relative_to(REPO / 'models')}"
              for p in (REPO / "models").rglob("*") if p.is_file() and "__pycache__" not in p.parts}
    modules = {str(p.relative_to(REPO)) for p in (REPO / "nsimp_drake").rglob("*.py")}
    assert models <= names and modules <= names
    assert "nsimp_drake/models/package.xml" in names
