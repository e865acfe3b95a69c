"""Reading arm description files (URDF or SDF) with no network access.

`make_parser` resolves `package://nsimp_models/...` to the project's `models/` (and a
user's own package, given its `package.xml`). The other functions read what Drake's
parser leaves out of a file: the effort limits of joints that have no transmission (a
URDF joint's `<limit effort>` only becomes an actuator limit through a transmission),
and a copy of the file with every moving link's inertia scaled (the simulated plant's
mass perturbation: a body's default inertia cannot be changed once it is parsed).
"""

from __future__ import annotations

import importlib.resources
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

__all__ = ["MODELS_DIR", "file_joint_efforts", "make_parser", "model_format", "moving_links",
           "resolve_model", "scaled_inertia_text"]



def _models_dir() -> Path:
    # Installed (wheel or editable), models/ is the data package nsimp_drake.models; a
    # wheel is always unpacked on disk, so the resource is a real folder Drake can read.
    try:
        return Path(str(importlib.resources.files("nsimp_drake.models")))
    except ModuleNotFoundError:  # a bare checkout on sys.path, never installed
        return Path(__file__).resolve().parents[2] / "models"


MODELS_DIR = _models_dir()
"""The project's `models/` folder (installed as `nsimp_drake.models`): the `nsimp_models`
package."""

_DRAKE_XMLNS = "http://drake.mit.edu"
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def make_parser(plant: MultibodyPlant, package_xml: str = "") -> Parser:
    """A Parser whose package map resolves `package://nsimp_models/...` to our `models/`.

    `package_xml`, if given, adds the user's own package (its `package.xml` file).
    """
    ours = MODELS_DIR / "package.xml"
    if not ours.is_file():
        raise FileNotFoundError(
            f"cannot find {ours}: the nsimp_drake install lacks its models; reinstall it"
        )
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(ours))
    if package_xml:
        parser.package_map().AddPackageXml(str(package_xml))
    return parser


def resolve_model(model: str, package_xml: str = "") -> Path:
    """The file a model path or `package://` URL names (FileNotFoundError if there is none)."""
    if "://" in model:
        parser = make_parser(MultibodyPlant(0.0), package_xml)
        try:
            path = Path(parser.package_map().ResolveUrl(model))
        except RuntimeError as error:
            raise FileNotFoundError(f"cannot resolve {model}: {str(error).splitlines()[0]}") from None
    else:
        path = Path(model)
    if not path.is_file():
        raise FileNotFoundError(f"no such model file: {path}")
    return path


def model_format(path: Path) -> str:
    """'urdf' or 'sdf', from the file name (ValueError for anything else)."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".urdf", ".sdf"):
        raise ValueError(f"{path}: an arm model must be a .urdf or .sdf file")
    return suffix[1:]


def _sdf_model(root: ET.Element) -> ET.Element:
    model = root.find("model")
    if model is None:
        raise ValueError("the SDF file has no <model>")
    return model


def file_joint_efforts(path: Path) -> dict[str, float]:
    """{joint name: effort limit [N m or N]} for the joints whose file gives one (> 0)."""
    root = ET.parse(path).getroot()
    efforts = {}
    if model_format(path) == "urdf":
        for joint in root.iter("joint"):
            limit = joint.find("limit")
            if limit is not None and limit.get("effort") is not None:
                efforts[joint.get("name")] = float(limit.get("effort"))
    else:
        for joint in _sdf_model(root).iter("joint"):
            effort = joint.find("axis/limit/effort")
            if effort is not None and effort.text:
                efforts[joint.get("name")] = float(effort.text)
    return {name: value for name, value in efforts.items() if value > 0.0}


def _moving_links(path: Path) -> tuple[ET.ElementTree, bool, list[tuple[ET.Element, ET.Element]]]:
    """(tree, is URDF, [(link, its <mass>)]) for each link with a positive mass that is some
    joint's child (not the base, which is welded to the world)."""
    ET.register_namespace("drake", _DRAKE_XMLNS)
    tree = ET.parse(path)
    urdf = model_format(path) == "urdf"
    robot = tree.getroot() if urdf else _sdf_model(tree.getroot())
    if urdf:
        children = {joint.find("child").get("link") for joint in robot.iter("joint")
                    if joint.find("child") is not None}
    else:
        children = {joint.findtext("child", "").strip() for joint in robot.iter("joint")}
    links = []
    for link in robot.iter("link"):
        mass = link.find("inertial/mass")
        if link.get("name") in children and mass is not None and _mass(mass, urdf) > 0.0:
            links.append((link, mass))
    return tree, urdf, links


def _mass(element: ET.Element, urdf: bool) -> float:
    return float(element.get("value") if urdf else element.text)


def moving_links(path: Path) -> list[str]:
    """Names of the links a mass perturbation scales: the massive ones that some joint moves."""
    return [link.get("name") for link, _ in _moving_links(path)[2]]


def scaled_inertia_text(path: Path, factor_of: Callable[[str], float]) -> tuple[str, dict[str, float]]:
    """The file's text with each moving link's mass and inertia tensor times `factor_of(link)`.

    The centres of mass stay put. Links that are no joint's child (the base, welded to
    the world, where a change has no effect) and massless links are left alone (see
    `moving_links`). Returns (text, {link name: factor}).
    """
    tree, urdf, links = _moving_links(path)
    factors: dict[str, float] = {}
    for link, mass in links:
        factor = factor_of(link.get("name"))
        factors[link.get("name")] = factor
        value = _mass(mass, urdf) * factor
        if urdf:
            mass.set("value", repr(value))
        else:
            mass.text = repr(value)
        inertia = link.find("inertial/inertia")
        if inertia is None:
            continue
        for key in _INERTIA_KEYS:
            if urdf and inertia.get(key) is not None:
                inertia.set(key, repr(float(inertia.get(key)) * factor))
            elif not urdf and inertia.find(key) is not None:
                element = inertia.find(key)
                element.text = repr(float(element.text) * factor)
    return ET.tostring(tree.getroot(), encoding="unicode"), factors
