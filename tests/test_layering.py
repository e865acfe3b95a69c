"""The package is layered one way: a module imports only from layers below its own.

Layers, lowest first (see `nsimp_drake/__init__.py` and each subpackage's docstring):

    0  validation
    1  control          (and never Drake's systems framework)
    2  arms
    3  controllers, plant, tasks   (siblings: none imports another)
    4  experiments
    5  hardware, viz
    6  cli

A module may import its own subpackage. Inside the package nothing imports the
top-level `nsimp_drake` namespace (the public API re-exports from below, so importing
it from inside would be circular). Imports are read with `ast`, so a lazy import inside
a function counts as much as one at the top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "nsimp_drake"

LAYERS = {
    "validation": 0,
    "control": 1,
    "arms": 2,
    "controllers": 3,
    "plant": 3,
    "tasks": 3,
    "experiments": 4,
    "hardware": 5,
    "viz": 5,
    "cli": 6,
}


def _unit(module: str) -> str | None:
    """The layer unit of a dotted module name inside the package (None for the root)."""
    parts = module.split(".")
    if parts[0] != "nsimp_drake":
        return None
    return parts[1] if len(parts) > 1 else ""


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, module) of every import in the file, relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    inside = path.is_relative_to(PACKAGE)
    package_parts = ["nsimp_drake", *path.relative_to(PACKAGE).parent.parts] if inside else []
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package_parts[: len(package_parts) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if module == "nsimp_drake":
                found += [(node.lineno, f"nsimp_drake.{alias.name}") for alias in node.names]
            else:
                found.append((node.lineno, module))
    return found


def layering_violations(package: Path = PACKAGE) -> list[str]:
    """One line per import that goes up, sideways between siblings, or to the root namespace."""
    violations = []
    for path in sorted(package.rglob("*.py")):
        relative = path.relative_to(package)
        if relative == Path("__init__.py"):
            continue  # the public API re-exports everything
        unit = relative.parts[0].removesuffix(".py")
        if unit not in LAYERS:
            violations.append(f"{relative}: module outside every layer ({unit!r}); add it to LAYERS")
            continue
        level = LAYERS[unit]
        for line, module in _imports(path):
            if unit == "control" and module.startswith("pydrake.systems"):
                violations.append(f"{relative}:{line}: control imports Drake's systems framework "
                                  f"({module})")
            target = _unit(module)
            if target is None or target == unit:
                continue
            if target == "":
                violations.append(f"{relative}:{line}: imports the top-level nsimp_drake namespace")
                continue
            if target not in LAYERS:
                continue  # a root module such as nsimp_drake.__init__ attributes
            if LAYERS[target] >= level:
                violations.append(f"{relative}:{line}: layer {unit} ({level}) imports {module} "
                                  f"(layer {target}, {LAYERS[target]})")
    return violations


def test_no_module_imports_upward_or_sideways():
    assert layering_violations() == []


def package_copy(tmp_path: Path) -> Path:
    """A copy of the package under `tmp_path`, to break on purpose."""
    import shutil

    copy = tmp_path / "nsimp_drake"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def test_the_check_catches_an_upward_import(tmp_path):
    """A copy of the package with one upward import added fails the check."""
    copy = package_copy(tmp_path)
    law = copy / "control" / "law.py"
    law.write_text(law.read_text() + "\nfrom nsimp_drake.experiments.scenario import Scenario\n")
    sideways = copy / "plant" / "disturbances.py"
    sideways.write_text(sideways.read_text() + "\nfrom nsimp_drake.tasks import trajectories\n")
    framework = copy / "control" / "nullspace.py"
    framework.write_text(framework.read_text() + "\nfrom pydrake.systems.framework import LeafSystem\n")
    violations = layering_violations(copy)
    assert any("control/law.py" in v and "experiments.scenario" in v for v in violations)
    assert any("plant/disturbances.py" in v and "tasks" in v for v in violations)
    assert any("control/nullspace.py" in v and "systems framework" in v for v in violations)
    assert len(violations) == 3


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_is_over_400_lines(path):
    lines = path.read_text(encoding="utf-8").count("\n")
    assert lines <= 400, f"{path.relative_to(PACKAGE)} has {lines} lines"


def test_every_subpackage_says_what_it_holds_and_may_import():
    for unit in LAYERS:
        init = PACKAGE / unit / "__init__.py"
        if not init.exists():
            continue
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8")))
        assert doc and "import" in doc, f"{unit}/__init__.py needs a docstring naming what it may import"


def test_public_api_names_import_from_the_package():
    import nsimp_drake

    for name in ("load_scenario", "Scenario", "make_diagram", "simulate", "compute_metrics",
                 "ArmDynamics", "NullSpaceImpedanceLaw", "NullSpaceImpedanceGains",
                 "NullSpaceImpedanceController", "NullSpaceBasis", "TaskReference"):
        assert name in nsimp_drake.__all__ and hasattr(nsimp_drake, name), name
    for name in nsimp_drake.__all__:
        assert getattr(nsimp_drake, name).__doc__, f"public {name} has no docstring"


def test_scripts_use_only_the_public_api():
    import nsimp_drake

    public = {f"nsimp_drake.{name}" for name in nsimp_drake.__all__}
    for script in sorted((PACKAGE.parent / "scripts").glob("*.py")):
        for line, module in _imports(script):
            if module.startswith("nsimp_drake"):
                assert module in public, f"{script.name}:{line} imports {module}, not the public API"


ARM_NAMES = ("iiwa", "panda")
"""Names of the project's arms; only `arms/` (their data) may say them in library code."""


def arm_names_outside_arms(package: Path = PACKAGE) -> list[str]:
    """One line per line of library code or scripts outside `arms/` that names a particular arm."""
    found = []
    for path in sorted([*package.rglob("*.py"), *(package.parent / "scripts").glob("*.py")]):
        relative = path.relative_to(package.parent)
        if relative.parts[:2] == ("nsimp_drake", "arms"):
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if any(name in line.lower() for name in ARM_NAMES):
                found.append(f"{relative}:{number}: {line.strip()}")
    return found


def test_no_code_outside_arms_names_a_particular_arm():
    """Per-arm data lives with the arm: no link name, number or mention of an arm elsewhere."""
    assert arm_names_outside_arms() == []


def test_the_arm_name_check_catches_one(tmp_path):
    copy = package_copy(tmp_path)
    friction = copy / "plant" / "joint_friction.py"
    friction.write_text(friction.read_text() + '\nELBOW = "iiwa_link_4"\n')
    assert [line.split(":")[0] for line in arm_names_outside_arms(copy)] == [
        "nsimp_drake/plant/joint_friction.py"]
