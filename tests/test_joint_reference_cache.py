"""The differential-IK joint references are cached on disk, keyed by what they depend on, and
a cache hit gives the identical reference.

A joint-space baseline's diagram needs two: the path that the check before the run samples
(`checks.sample_period_s`) and the baseline's own reference.
"""

import subprocess
import sys

import numpy as np
import pytest

from nsimp_drake.arms.config import ArmPreset
from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.experiments import joint_reference_cache as cache
from nsimp_drake.experiments.diagram import make_diagram
from nsimp_drake.experiments.scenario import load_scenario

REFERENCES_PER_DIAGRAM = 2  # the path check's and the baseline's
SHORT = ("{duration_s: 0.8, metrics_start_s: 0.1, disturbances: [], "
         "controller: !JointInverseDynamicsConfig {}}")


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """A fresh cache folder, and an empty in-process cache (as in a new process)."""
    monkeypatch.setenv(cache.CACHE_DIR_VARIABLE, str(tmp_path / "cache"))
    monkeypatch.setattr(cache, "_IN_PROCESS", {})
    return tmp_path / "cache"


def _reference(diagrams_dir, overrides=SHORT):
    _, handles = make_diagram(load_scenario(diagrams_dir / "seed_benchmark.yaml", overrides))
    return handles.controller.GetSubsystemByName("q_reference")


def _files(folder):
    return sorted((folder / "joint_reference").glob("*.npz"))


def _computed(monkeypatch) -> list:
    """Records every call of make_joint_reference (still computing it)."""
    calls = []
    original = cache.make_joint_reference
    monkeypatch.setattr(cache, "make_joint_reference",
                        lambda *args, **kwargs: calls.append(1) or original(*args, **kwargs))
    return calls


def test_a_hit_gives_the_identical_reference_without_computing_it(diagrams_dir, cache_dir,
                                                                  monkeypatch):
    calls = _computed(monkeypatch)
    scenario = load_scenario(diagrams_dir / "seed_benchmark.yaml", SHORT)
    make_diagram(scenario)
    fresh = cache._IN_PROCESS.copy()
    assert len(calls) == len(fresh) == len(_files(cache_dir)) == REFERENCES_PER_DIAGRAM
    assert not list(cache_dir.rglob("*.tmp"))
    monkeypatch.setattr(cache, "_IN_PROCESS", {})  # as another process would start
    make_diagram(scenario)
    assert len(calls) == REFERENCES_PER_DIAGRAM  # read from disk
    assert cache._IN_PROCESS.keys() == fresh.keys()
    times = np.linspace(0.0, 0.9, 181)
    for key, computed in fresh.items():
        read = cache._IN_PROCESS[key]
        for field in ("times", "q_knots", "v_knots"):
            assert np.array_equal(getattr(read, field), getattr(computed, field)), field
        for polynomial in ("q", "q_dot", "q_ddot"):
            assert np.array_equal(
                np.hstack([getattr(read, polynomial).value(t) for t in times]),
                np.hstack([getattr(computed, polynomial).value(t) for t in times]))
        assert read.config == computed.config


def test_the_key_changes_with_what_the_reference_depends_on(diagrams_dir, cache_dir):
    def scenario(change=lambda s: None):
        s = load_scenario(diagrams_dir / "seed_benchmark.yaml", SHORT)
        change(s)
        return s

    base = scenario()
    _, handles = make_diagram(base)
    trajectory = handles.trajectory_source.trajectory()
    key = cache.joint_reference_key(base, handles.q0, trajectory)
    changes = [lambda s: setattr(s, "duration_s", 0.9),
               lambda s: setattr(s, "q_desired", [0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.1]),
               lambda s: setattr(s, "p_FE_F", [0.0, 0.0, 0.11]),
               lambda s: setattr(s.trajectory, "segment_duration_s", 1.3),
               lambda s: setattr(s.controller.reference, "posture_gain", 3.0),
               lambda s: setattr(s.controller, "model_payload", PayloadConfig(mass_kg=1.0)),
               lambda s: setattr(s, "arm", ArmPreset(name="panda"))]
    keys = {key, cache.joint_reference_key(base, handles.q0 + 1e-9, trajectory)}
    keys |= {cache.joint_reference_key(scenario(change), handles.q0, trajectory)
             for change in changes}
    assert len(keys) == len(changes) + 2
    # The gains and the simulated plant's payload do not move the reference: the same key.
    same = scenario(lambda s: (setattr(s.controller, "kp", [900.0]),
                               setattr(s.plant, "payload", PayloadConfig(mass_kg=2.0))))
    assert cache.joint_reference_key(same, handles.q0, trajectory) == key


def test_another_process_reads_what_this_one_wrote(diagrams_dir, cache_dir, monkeypatch):
    calls = _computed(monkeypatch)
    _reference(diagrams_dir)
    assert len(calls) == REFERENCES_PER_DIAGRAM
    script = (
        "import sys\n"
        "from nsimp_drake.experiments import joint_reference_cache as cache\n"
        "from nsimp_drake.experiments.diagram import make_diagram\n"
        "from nsimp_drake.experiments.scenario import load_scenario\n"
        "cache.make_joint_reference = lambda *a, **k: sys.exit('computed, not read')\n"
        f"make_diagram(load_scenario({str(diagrams_dir / 'seed_benchmark.yaml')!r}, {SHORT!r}))\n")
    subprocess.run([sys.executable, "-c", script], check=True)


def test_a_damaged_file_is_recomputed_and_an_empty_setting_turns_the_disk_cache_off(
        diagrams_dir, cache_dir, monkeypatch):
    calls = _computed(monkeypatch)
    _reference(diagrams_dir)
    path, other = _files(cache_dir)
    path.write_bytes(b"not an npz file")
    monkeypatch.setattr(cache, "_IN_PROCESS", {})
    _reference(diagrams_dir)
    assert len(calls) == REFERENCES_PER_DIAGRAM + 1  # the damaged one only
    assert np.load(path)["q_knots"].shape[1] == 7  # rewritten whole
    monkeypatch.setenv(cache.CACHE_DIR_VARIABLE, "")
    assert cache.cache_dir() is None
    monkeypatch.setattr(cache, "_IN_PROCESS", {})
    path.unlink()
    other.unlink()
    _reference(diagrams_dir)
    assert len(calls) == 2 * REFERENCES_PER_DIAGRAM + 1 and not _files(cache_dir)


def test_the_default_folder_follows_xdg_and_is_outside_the_source_tree(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.CACHE_DIR_VARIABLE, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / "nsimp_drake"
    monkeypatch.delenv("XDG_CACHE_HOME")
    folder = cache.cache_dir()
    assert folder.name == "nsimp_drake" and folder.parent.name == ".cache"
    assert not folder.resolve().is_relative_to(cache.MODELS_DIR.parent.resolve())
