"""Self-contained Meshcat replays (`nsimp_drake.viz.replay`), checked headless and in Chromium.

The headless tests read the HTML itself: Drake's StaticHtml embeds each scene command
as a base64 msgpack `data:` URL, whose strings (paths, property names) are plain UTF-8
bytes after base64 decoding, so no msgpack library is needed.

The real-browser test opens the file from disk in headless Chromium. It skips only when
Chromium or the `playwright` package is missing and NSIMP_REQUIRE_BROWSER is unset;
with NSIMP_REQUIRE_BROWSER=1 a missing browser is a failure.
"""

from __future__ import annotations

import base64
import importlib.util
import os
import re
import time
from pathlib import Path

import numpy as np
import pytest

from nsimp_drake.experiments.diagram import make_plant_dynamics
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.scenario import Scenario, load_scenario
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.plant.disturbances import JointTorque, NullSpaceTorque
from nsimp_drake.tasks.trajectories import HoldPoseConfig
from nsimp_drake.viz import browser
from nsimp_drake.viz.replay import (
    ACTUAL_PATH,
    ARM_PREFIX,
    DESIRED_PATH,
    ELBOW_TRACE,
    FORCES,
    GHOST_PREFIX,
    TARGET_TRIAD,
    arrow_pose,
    write_recording_html,
)

REPO = Path(__file__).resolve().parents[1]
PULSE = "collision_link4"  # the ForcePulse of diagrams/collision.yaml: 2.0 s to 2.1 s
FRAME_RATE_HZ = 30.0


def _payloads(html: str) -> list[bytes]:
    """The decoded command payloads StaticHtml embeds (one per scene command)."""
    return [base64.b64decode(b64) for b64 in
            re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)', html)]


@pytest.fixture(scope="module")
def collision_run():
    """A real closed-loop run: diagrams/collision.yaml shortened to 2.5 s (pulse at 2.0 s)."""
    scenario = load_scenario(REPO / "diagrams" / "collision.yaml", overrides="duration_s: 2.5")
    log, _ = simulate(scenario)
    return scenario, log


@pytest.fixture(scope="module")
def recording(collision_run, tmp_path_factory) -> tuple[Path, float]:
    scenario, log = collision_run
    path = tmp_path_factory.mktemp("replay") / "recording.html"
    start = time.perf_counter()
    written = write_recording_html(log, scenario, path, frame_rate_hz=FRAME_RATE_HZ)
    elapsed = time.perf_counter() - start
    assert written == path
    return path, elapsed


# -------------------------------------------------------------------------------- headless
def test_recording_is_a_self_contained_html_file(recording):
    path, elapsed = recording
    assert path.is_file()
    html = path.read_text(encoding="utf-8")
    assert html.lstrip().lower().startswith("<!doctype html>")
    assert elapsed < 10.0, f"writing a 2.5 s replay took {elapsed:.1f} s"
    # Nothing is loaded from the network: no external scripts, stylesheets, imports or fetches.
    external = re.findall(r"""<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""",
                          html, flags=re.IGNORECASE)
    assert external == []
    assert re.findall(r"""@import\s+(?:url\()?\s*["']?https?://""", html, flags=re.IGNORECASE) == []
    assert re.findall(r"""fetch\(\s*["'`]https?://""", html) == []
    assert "<script" in html and len(html) > 1_000_000, "the viewer's JavaScript should be inline"


def test_recording_holds_the_scene_items_and_the_animation(recording):
    payloads = _payloads(recording[0].read_text(encoding="utf-8"))
    assert len(payloads) > 50
    blob = b"\n".join(payloads)
    for path in (DESIRED_PATH, f"{ACTUAL_PATH}/0", f"{ELBOW_TRACE}/0", TARGET_TRIAD,
                 f"{FORCES}/{PULSE}", f"{ARM_PREFIX}/iiwa14/iiwa_link_4",
                 f"{GHOST_PREFIX}/iiwa14/iiwa_link_4"):
        assert path.encode() in blob, f"{path} is not in the recording"
    for link in range(8):
        assert f"{ARM_PREFIX}/iiwa14/iiwa_link_{link}".encode() in blob
    animations = [p for p in payloads if b"set_animation" in p]
    assert len(animations) == 1
    # The animation moves the arm and the target, and switches the arrow and the trace on.
    for needle in (f"{ARM_PREFIX}/iiwa14/iiwa_link_4".encode(), TARGET_TRIAD.encode(),
                   f"{FORCES}/{PULSE}".encode(), b"visible"):
        assert needle in animations[0]


def test_arrow_pose_points_along_the_direction():
    X = arrow_pose([0.1, 0.2, 0.3], [0.0, 50.0, 0.0])
    np.testing.assert_allclose(X.rotation().matrix()[:, 2], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(X.translation(), [0.1, 0.2, 0.3])
    assert np.isclose(np.linalg.det(X.rotation().matrix()), 1.0)
    with pytest.raises(ValueError, match="nonzero"):
        arrow_pose([0, 0, 0], [0, 0, 0])


def test_generalized_disturbances_get_elbow_arrows(tmp_path):
    """A synthetic log (no simulation needed) with a null-space push and a joint load."""
    scenario = Scenario(name="synthetic", duration_s=1.0, trajectory=HoldPoseConfig(),
                        disturbances=[NullSpaceTorque(name="push", start_s=0.2, duration_s=0.4, ramp_s=0.1),
                                      JointTorque(name="load", start_s=0.5, duration_s=0.3)])
    dynamics = make_plant_dynamics(scenario)
    t = np.arange(0.0, 1.0, 1e-3)
    q0 = scenario.initial_posture()
    q = q0 + 0.05 * np.outer(np.sin(2 * np.pi * t), np.ones(7))
    p_WE = np.array([dynamics.pose(qk).translation() for qk in q])
    N, n = q.shape
    log = RunLog(scenario_name="synthetic", t=t, q=q, v=np.zeros((N, n)), tau=np.zeros((N, n)),
                 gamma=np.zeros((N, n)), e_t=np.zeros((N, 6)), e_v=np.zeros((N, 6)), nu=np.zeros((N, 1)),
                 p_WE=p_WE, p_WE_desired=np.repeat(p_WE[:1], N, axis=0), q_desired=q0,
                 disturbances=[], wall_time_s=0.0)
    path = write_recording_html(log, scenario, tmp_path / "synthetic.html", frame_rate_hz=20.0)
    payloads = _payloads(path.read_text(encoding="utf-8"))
    animation = next(p for p in payloads if b"set_animation" in p)
    for name in ("push", "load"):
        assert f"{FORCES}/{name}".encode() in animation
    with pytest.raises(ValueError, match="frame_rate_hz"):
        write_recording_html(log, scenario, tmp_path / "bad.html", frame_rate_hz=0.0)


# ---------------------------------------------------------------------------- real browser
def _require_browser() -> None:
    reason = browser.browser_unavailable_reason()
    if reason is None:
        return
    required = os.environ.get("NSIMP_REQUIRE_BROWSER", "").strip().lower() not in ("", "0", "false", "no")
    if required:
        pytest.fail(f"NSIMP_REQUIRE_BROWSER is set, but the real-browser test cannot run: {reason}")
    pytest.skip(f"no browser for the real-browser replay test: {reason} "
                "(set NSIMP_REQUIRE_BROWSER=1 to make this a failure)")


def _count(png: Path, predicate) -> int:
    rgb = browser.read_png_rgb(png).astype(int)
    return int(predicate(rgb[..., 0], rgb[..., 1], rgb[..., 2]).sum())


def _orange(r, g, b):  # the iiwa's orange rings (and the actual-path trace)
    return (r > 190) & (g > 80) & (g < 175) & (b < 90)


def _red(r, g, b):  # the force arrow (and the target triad's x axis)
    return (r > 170) & (g < 70) & (b < 70)


def test_recording_opens_and_animates_in_chromium(recording, collision_run, tmp_path):
    _require_browser()
    path, _ = recording
    scenario, log = collision_run
    shots = tmp_path / "screenshots"
    with browser.open_recording(path) as page:
        # --- the scene, read from the viewer's own scene tree
        assert page.external_requests == [], "the replay tried to reach the network"
        assert page.console_errors == []
        assert page.animation_duration() == pytest.approx(log.t[-1] - log.t[0], abs=1.5 / FRAME_RATE_HZ)
        objects = {o["path"]: o for o in page.scene_objects("/nsimp")}
        arm_links = {p.split("/")[4] for p, o in objects.items()
                     if p.startswith(f"{ARM_PREFIX}/iiwa14/") and o["type"] == "Mesh" and o["vertices"] > 0}
        assert arm_links == {f"iiwa_link_{i}" for i in range(8)}
        line = objects[f"{DESIRED_PATH}/<object>"]
        assert line["type"] == "Line" and line["vertices"] >= 2
        ghost = [o for p, o in objects.items() if p.startswith(GHOST_PREFIX) and o["type"] == "Mesh"]
        assert len(ghost) > 10 and all(o["opacity"] == pytest.approx(0.3) for o in ghost)

        # --- the animation: poses follow the log, the arrow shows only during the pulse
        dynamics = make_plant_dynamics(scenario)
        plant = dynamics.plant
        context = plant.CreateDefaultContext()
        link4 = plant.GetBodyByName("iiwa_link_4")
        for frame in (15, 63, 72):  # 0.5 s, 2.1 s (just after the hit), 2.4 s
            t = frame / FRAME_RATE_HZ
            page.seek(t)
            plant.SetPositions(context, log.q[np.argmin(np.abs(log.t - t))])
            expected = plant.EvalBodyPoseInWorld(context, link4).translation()
            shown = page.world_position(f"{ARM_PREFIX}/iiwa14/iiwa_link_4")
            np.testing.assert_allclose(shown, expected, atol=1e-4, err_msg=f"link 4 at t = {t} s")
        page.seek(1.0)
        assert page.is_visible(f"{FORCES}/{PULSE}") is False
        early_trace = sum(o["visible"] for o in page.scene_objects(ACTUAL_PATH))
        page.seek(2.05)
        assert page.is_visible(f"{FORCES}/{PULSE}") is True
        late_trace = sum(o["visible"] for o in page.scene_objects(ACTUAL_PATH))
        assert late_trace > early_trace > 0

        # --- screenshots: not blank, and different at different times
        before = page.screenshot_at(0.5, shots / "t0.50.png")
        during = page.screenshot_at(2.05, shots / "t2.05.png")
        page.set_visible("/nsimp", False)
        empty = page.screenshot_at(2.05, shots / "empty_scene.png")
        page.set_visible("/nsimp", True)
    for png in (before, during):
        stats = browser.image_stats(png)
        assert (stats["width"], stats["height"]) == (1280, 720)
        assert stats["std"] > 5.0 and stats["distinct_colours"] > 200, f"{png} looks blank: {stats}"
        assert _count(png, _orange) > 1000, f"{png}: the arm's orange rings are not visible"
        assert browser.image_difference(png, empty) > 0.03, f"{png} barely differs from an empty scene"
    assert browser.image_difference(before, during) > 0.001, "the two animation times look the same"
    assert _count(during, _red) > _count(before, _red) + 300, "the force arrow does not show at 2.05 s"
    print(f"screenshots: {before} {during} {empty}")


def test_screenshot_script_writes_pngs(recording, tmp_path, capsys):
    _require_browser()
    spec = importlib.util.spec_from_file_location("screenshot_recording",
                                                  REPO / "scripts" / "screenshot_recording.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    out = tmp_path / "shots"
    assert script.main([str(recording[0]), "--out", str(out), "--times", "0.5", "2.05",
                        "--size", "640x360"]) == 0
    pngs = sorted(out.glob("recording_t*.png"))
    assert [p.name for p in pngs] == ["recording_t000.500.png", "recording_t002.050.png"]
    assert browser.image_stats(pngs[0])["width"] == 640
    assert "objects under /nsimp" in capsys.readouterr().out


@pytest.mark.parametrize("required, outcome", [("", pytest.skip.Exception), ("0", pytest.skip.Exception),
                                               ("1", pytest.fail.Exception)])
def test_browser_gate_skips_only_when_not_required(monkeypatch, required, outcome):
    monkeypatch.setattr(browser, "browser_unavailable_reason", lambda: "no chromium here")
    monkeypatch.setenv("NSIMP_REQUIRE_BROWSER", required)
    with pytest.raises(outcome, match="no chromium here"):
        _require_browser()
