"""The 3-D scene recordings (orbitdeck.api.scenes) decoded back and checked against their inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orbitdeck.api import scenes
from orbitdeck.physics.constants import MOON_RADIUS_KM
from tests.dashboard.viser_file import created, decode, updates


def lunar_result(n: int = 4001, thrust: bool = True) -> dict:
    """A circular polar orbit sampled n times, with thrust on in alternate quarters (shape only, not physics)."""
    t = np.linspace(0.0, 2 * 86400.0, n)
    a = MOON_RADIUS_KM + 100.0
    w = math.sqrt(4902.8 / a**3)
    th = w * t
    r = np.stack([a * np.cos(th), np.zeros_like(th), a * np.sin(th)], axis=1)
    v = np.stack([-a * w * np.sin(th), np.zeros_like(th), a * w * np.cos(th)], axis=1)
    out = {
        "status": "succeeded", "t_s": t.tolist(), "r_rotating_km": r.tolist(), "v_rotating_kms": v.tolist(),
        "r_inertial_km": r.tolist(), "v_inertial_kms": v.tolist(),
        "earth_dir_rotating": np.tile([1.0, 0.0, 0.0], (n, 1)).tolist(),
        "sun_dir_rotating": np.stack([np.cos(t / 1e6), np.sin(t / 1e6), 0 * t], axis=1).tolist(),
    }
    if thrust:
        on = (np.floor(t / 21600.0) % 2 == 0).astype(float)
        u_rtn = np.stack([0 * t, 2e-8 * on, 1e-8 * on], axis=1)  # transverse + normal, km/s^2
        rhat = r / np.linalg.norm(r, axis=1, keepdims=True)
        nhat = np.cross(r, v) / np.linalg.norm(np.cross(r, v), axis=1, keepdims=True)
        that = np.cross(nhat, rhat)
        u_rot = u_rtn[:, 1:2] * that + u_rtn[:, 2:3] * nhat
        out.update(u_rtn_kms2=u_rtn.tolist(), u_rotating_kms2=u_rot.tolist(),
                   thrust_N=(np.linalg.norm(u_rtn, axis=1) * 1e3 * 500.0).tolist())
    return out


@pytest.fixture(scope="module")
def lunar():
    result = lunar_result()
    return result, decode(scenes.scene_recording(result))


def test_moon_sphere_has_the_lunar_radius_and_a_grid(lunar):
    _, payload = lunar
    moon = created(payload, "/moon/body")
    assert moon["type"] == "IcosphereMessage"
    assert moon["props"]["radius"] == pytest.approx(MOON_RADIUS_KM / scenes.KM_PER_UNIT)
    grid = created(payload, "/moon/grid")["props"]["points"].reshape(-1, 2, 3)
    radii = np.linalg.norm(grid, axis=2)
    assert np.allclose(radii, 1.002 * MOON_RADIUS_KM / 1000.0, rtol=1e-5)  # all on (just above) the surface
    lat = np.degrees(np.arcsin(grid[..., 2] / radii))
    assert {round(x) for x in lat[np.abs(lat) < 89].ravel()} >= {-60, -30, 0, 30, 60}
    axes = created(payload, "/moon/selenographic_axes")["props"]["points"].reshape(-1, 2, 3)
    assert np.allclose(axes[:, 1] / np.linalg.norm(axes[:, 1], axis=1, keepdims=True), np.eye(3), atol=1e-6)


def test_trail_draws_whole_revolutions_within_the_budget(lunar):
    result, payload = lunar
    seg = created(payload, "/rotating_frame/trail")["props"]["points"].reshape(-1, 2, 3)
    r = np.asarray(result["r_rotating_km"]) / 1000.0
    revs = scenes.revolution_ranges(r[:, 2])
    assert 20 < len(revs) < 30  # about 24.5 revolutions in 2 days
    assert len(seg) <= scenes.MAX_TRAIL_POINTS
    assert np.allclose(seg[0, 0], r[0], atol=1e-5) and np.allclose(seg[-1, 1], r[-1], atol=1e-5)  # first and last kept
    assert np.allclose(np.linalg.norm(seg, axis=2), np.linalg.norm(r[0]), rtol=1e-6)  # on the circular orbit
    legend = created(payload, "/legend")["props"]["text"]
    drawn = int(legend.split(" of ")[0])
    assert f"of {len(revs)} revolutions" in legend and 1 < drawn < len(revs)


@pytest.mark.parametrize("per_rev,tol", [(12, 2e-4), (4, 2e-2)])
def test_hermite_path_follows_a_circle_between_sparse_samples(per_rev, tol):
    w = 2 * math.pi / per_rev  # rad per sample
    t = np.arange(per_rev + 1, dtype=float)
    r = np.stack([np.cos(w * t), np.sin(w * t), 0 * t], axis=1)
    v = np.stack([-w * np.sin(w * t), w * np.cos(w * t), 0 * t], axis=1)
    pts, times = scenes.hermite_path(t, r, v, 16)
    assert len(pts) == 16 * per_rev + 1 and np.allclose(pts[::16], r)
    assert np.abs(np.linalg.norm(pts, axis=1) - 1.0).max() < tol
    phase_error = np.angle(np.exp(1j * (np.arctan2(pts[:, 1], pts[:, 0]) - w * times)))
    assert np.abs(phase_error).max() < 3 * tol


def test_revolution_ranges_split_at_ascending_nodes():
    th = np.linspace(0.0, 2 * math.pi * 3.5, 701) - 0.1  # starts just south of the node
    ranges = scenes.revolution_ranges(np.sin(th))
    assert len(ranges) == 5  # partial, 3 whole revolutions, partial
    assert ranges[0][0] == 0 and ranges[-1][1] == 700
    for (a, b), (c, d) in zip(ranges[:-1], ranges[1:]):
        assert b == c and np.sin(th[c - 1]) < 0 <= np.sin(th[c])
    assert scenes.revolution_ranges(np.ones(10)) == [(0, 9)]


def test_trail_colour_runs_from_zero_to_the_peak_thrust(lunar):
    result, payload = lunar
    colors = created(payload, "/rotating_frame/trail")["props"]["colors"].reshape(-1, 2, 3)
    first = colors[:, 0]
    assert (first == scenes.colormap(np.array([0.0]), 0, 1)[0]).all(axis=1).any()  # thrust off: low end
    assert (first == scenes.colormap(np.array([1.0]), 0, 1)[0]).all(axis=1).any()  # peak thrust: high end


def test_thrust_arrows_point_along_the_control(lunar):
    result, payload = lunar
    arrows = created(payload, "/rotating_frame/thrust_vectors")["props"]["points"].reshape(-1, 2, 3)
    assert 0 < len(arrows) <= scenes.MAX_ARROWS
    d = arrows[:, 1] - arrows[:, 0]
    r_all = np.asarray(result["r_rotating_km"]) / 1000.0
    u_all = np.asarray(result["u_rotating_kms2"])
    for start, direction in zip(arrows[:, 0], d):
        k = int(np.argmin(np.linalg.norm(r_all - start, axis=1)))
        u = u_all[k] / np.linalg.norm(u_all[k])
        assert np.dot(direction / np.linalg.norm(direction), u) == pytest.approx(1.0, abs=1e-5)


def test_inertial_trail_is_recorded_hidden(lunar):
    _, payload = lunar
    vis = [m["visible"] for _, m in updates(payload, "/inertial_frame", "SetSceneNodeVisibilityMessage")]
    assert vis and vis[0] is False
    created(payload, "/inertial_frame/trail")


def test_playback_moves_the_spacecraft_and_the_sun(lunar):
    result, payload = lunar
    assert payload["durationSeconds"] == pytest.approx(scenes.ANIMATION_FRAMES * scenes.FRAME_SECONDS)
    moves = updates(payload, "/spacecraft", "SetPositionMessage")
    assert len(moves) >= scenes.ANIMATION_FRAMES
    times = [t for t, _ in moves]
    assert times == sorted(times) and times[-1] > times[0]
    assert np.allclose(moves[-1][1]["position"], np.asarray(result["r_rotating_km"][-1]) / 1000.0, atol=1e-6)
    sun = created(payload, "/sun_direction")["props"]["points"].reshape(-1, 2, 3)
    assert np.allclose(sun[0, 1] / np.linalg.norm(sun[0, 1]), result["sun_dir_rotating"][0], atol=1e-6)
    labels = [m["updates"]["text"] for _, m in updates(payload, "/spacecraft/time", "SceneNodeUpdateMessage") if "text" in m["updates"]]
    assert labels[-1].startswith("t = 2.000 d")
    tail = [m["updates"]["points"] for _, m in updates(payload, "/current_revolution", "SceneNodeUpdateMessage")]
    assert len(tail) >= scenes.ANIMATION_FRAMES - 1
    assert np.allclose(tail[-1].reshape(-1, 2, 3)[-1, 1], moves[-1][1]["position"], atol=1e-5)  # ends at the spacecraft


def test_unpowered_result_is_coloured_by_time():
    payload = decode(scenes.scene_recording(lunar_result(n=500, thrust=False)))
    seg = created(payload, "/rotating_frame/trail")["props"]["points"].reshape(-1, 2, 3)
    # 20 samples per revolution: every revolution drawn, each interval split in ceil(64 / 20) = 4
    assert len(seg) == 499 * 4
    legend = created(payload, "/legend")["props"]["text"]
    assert "colour: time 0 … 2.00 d" in legend and "all 25 revolutions" in legend
    with pytest.raises(KeyError):
        created(payload, "/rotating_frame/thrust_vectors")


def test_formation_scene_scales_the_relative_orbit():
    t = np.linspace(0.0, 86164.0, 361)
    w = 2 * math.pi / 86164.0
    r = np.stack([50 * np.sin(w * t), 100 * np.cos(w * t), 100 * np.sin(w * t)], axis=1)
    a = -(w**2) * r
    result = {"status": "succeeded", "t_s": t.tolist(), "r_rel_m": r.tolist(), "a_cmd_ms2": a.tolist(),
              "a_mag_ms2": np.linalg.norm(a, axis=1).tolist(), "sun_dir": np.tile([0.0, 1.0, 0.0], (361, 1)).tolist()}
    payload = decode(scenes.scene_recording(result))
    assert created(payload, "/target")["type"] == "BoxMessage"
    seg = created(payload, "/chaser_trail")["props"]["points"].reshape(-1, 2, 3)
    assert np.abs(seg).max() == pytest.approx(2.0, rel=1e-5)  # largest relative coordinate drawn at 2 units
    scale = 2.0 / np.abs(r).max()
    assert np.allclose(seg[0, 0], r[0] * scale, atol=1e-5)
    assert "grid cell = 50 m" in created(payload, "/legend")["props"]["text"]
    # mission time in minutes for a run shorter than a day (here a sidereal day), days beyond; not raw seconds
    assert created(payload, "/chaser/time")["props"]["text"] == "t = 0.0 min"
    sun = created(payload, "/sun_direction")["props"]["points"].reshape(-1, 2, 3)
    assert np.allclose(sun[0, 1] / np.linalg.norm(sun[0, 1]), [0.0, 1.0, 0.0])


def test_results_without_positions_are_refused():
    with pytest.raises(ValueError, match="neither"):
        scenes.scene_recording({"status": "succeeded", "t_s": [0.0, 1.0]})
    with pytest.raises(ValueError, match="fewer than two"):
        scenes.scene_recording({"t_s": [0.0], "r_rotating_km": [[2000.0, 0.0, 0.0]]})


@pytest.mark.parametrize("n,m", [(1, 3000), (2, 3000), (3000, 3000), (3001, 3000), (100000, 3000), (10, 3)])
def test_downsample_indices_keep_the_ends(n, m):
    idx = scenes.downsample_indices(n, m)
    assert idx[0] == 0 and idx[-1] == n - 1
    assert len(idx) == min(n, m) and np.all(np.diff(idx) > 0)


# --- a real control result (thesis Table 5.1 node-only, 0.03 day) --------------------------------


@pytest.fixture(scope="module")
def control():
    from orbitdeck.jobs.presets import load_preset
    from orbitdeck.jobs.runner import run_job

    result = run_job(load_preset("thesis-table-5.1-node-only"))
    assert result["status"] == "succeeded", result["status"]
    return result, decode(scenes.scene_recording(result))


def test_control_scene_trail_is_coloured_by_the_jobs_thrust_magnitude(control):
    result, payload = control
    t, thrust = np.asarray(result["t_s"]), np.asarray(result["thrust_N"])
    seg = created(payload, "/rotating_frame/trail")["props"]["points"].reshape(-1, 2, 3)
    colors = created(payload, "/rotating_frame/trail")["props"]["colors"].reshape(-1, 2, 3)
    r = np.asarray(result["r_rotating_km"]) / scenes.KM_PER_UNIT
    # under one revolution: every output sample drawn, one segment per interval, coloured at its mid-time
    assert len(seg) == len(t) - 1 and np.allclose(seg[:, 0], r[:-1], atol=1e-5)
    expected = scenes.colormap(np.interp(0.5 * (t[:-1] + t[1:]), t, thrust), 0.0, thrust.max())
    assert np.abs(colors[:, 0].astype(int) - expected.astype(int)).max() <= 1
    # the node-only thrust rises from ~0 to its peak mid-arc and falls again (thesis Fig 5.1): both ends of the map are used
    assert colors[:, 0, 0].max() > 200 and colors[:, 0, 0].min() < 80
    legend = created(payload, "/legend")["props"]["text"]
    assert f"thrust 0 … {thrust.max():.4g} N" in legend and f"{result['thrust_max_N']:.4g}" in legend


def test_control_scene_arrows_follow_the_jobs_control_direction(control):
    result, payload = control
    arrows = created(payload, "/rotating_frame/thrust_vectors")["props"]["points"].reshape(-1, 2, 3)
    r = np.asarray(result["r_rotating_km"]) / scenes.KM_PER_UNIT
    u = np.asarray(result["u_rotating_kms2"])
    mag = np.linalg.norm(u, axis=1)
    assert 10 < len(arrows) <= len(r)
    for start, tip in arrows:
        k = int(np.argmin(np.linalg.norm(r - start, axis=1)))
        assert np.linalg.norm(r[k] - start) < 1e-5
        d = tip - start
        assert np.dot(d, u[k]) / (np.linalg.norm(d) * mag[k]) == pytest.approx(1.0, abs=1e-5)
        assert np.linalg.norm(d) == pytest.approx(0.25 * mag[k] / mag.max(), rel=1e-4)  # length ∝ |u|
    # node-only control is out of plane: arrows are (nearly) along the orbit normal
    h = np.cross(np.asarray(result["r_rotating_km"]), np.asarray(result["v_rotating_kms"]))
    k = int(np.argmax(mag))
    assert abs(np.dot(u[k], h[k])) / (mag[k] * np.linalg.norm(h[k])) > 0.95
    labels = [m["updates"]["text"] for _, m in updates(payload, "/spacecraft/time", "SceneNodeUpdateMessage") if "text" in m["updates"]]
    shown = [float(x.split("|F| = ")[1].split(" N")[0]) for x in labels]  # the playback label's thrust, per frame
    assert max(shown) <= result["thrust_max_N"] + 1e-4 and max(shown) > 0.95 * result["thrust_max_N"]


# --- camera and labels (issue 12) --------------------------------------------------------------


def _camera(payload) -> dict:
    out = {}
    for _, m in payload["messages"]:
        if m["type"].startswith("SetCamera"):
            out.update({k: np.asarray(v) if isinstance(v, list) else v for k, v in m.items() if k not in ("type", "initial")})
    return out


def test_camera_is_framed_on_the_orbit_and_zooms_onto_it(lunar):
    result, payload = lunar
    cam = _camera(payload)
    r0 = np.asarray(result["r_rotating_km"][0]) / scenes.KM_PER_UNIT
    moon = MOON_RADIUS_KM / scenes.KM_PER_UNIT
    # scroll-zoom closes in on the look-at point: a point of the orbit, 100 km above the surface (not the Moon's centre)
    assert np.allclose(cam["look_at"], r0) and np.linalg.norm(cam["look_at"]) - moon == pytest.approx(0.1, rel=1e-6)
    # the camera stands outside the orbit, about one orbit radius away (the orbit fills the view, not the whole Moon)
    dist = np.linalg.norm(cam["position"] - cam["look_at"])
    assert np.linalg.norm(cam["position"]) > np.linalg.norm(r0) and dist == pytest.approx(scenes.CAMERA_OFFSET * np.linalg.norm(r0))
    # the segment from the camera to the look-at point stays outside the Moon
    s = np.linspace(0.0, 1.0, 200)[:, None]
    assert np.linalg.norm(cam["position"] + s * (cam["look_at"] - cam["position"]), axis=1).min() >= np.linalg.norm(r0) - 1e-9
    assert cam["near"] < 0.1 * dist


def test_legend_is_anchored_inside_the_initial_view(lunar):
    """The long legend label starts at the view's left side (it read off the right edge when anchored below the Moon)."""
    _, payload = lunar
    cam = _camera(payload)
    assert created(payload, "/legend")["props"]["anchor"] == "top-left"   # the text reads rightwards and down from its anchor
    anchor = np.asarray(updates(payload, "/legend", "SetPositionMessage")[0][1]["position"])
    forward = cam["look_at"] - cam["position"]
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rel = anchor - cam["position"]
    depth = rel @ forward
    half_h = depth * math.tan(scenes.CAMERA_FOV_RAD / 2)
    x, y = (rel @ right) / half_h, (rel @ up) / half_h   # in units of the half-height (the view is wider than high)
    assert depth > 0 and -1.4 < x < -1.0 and -1.0 < y < -0.5


def test_formation_scene_labels_time_in_target_orbits():
    period = 86164.0
    t = np.linspace(0.0, 3 * period, 361)
    w = 2 * math.pi / period
    r = np.stack([50 * np.sin(w * t), 100 * np.cos(w * t), 100 * np.sin(w * t)], axis=1)
    result = {"status": "succeeded", "t_s": t.tolist(), "r_rel_m": r.tolist(), "orbit": {"period_s": period}}
    payload = decode(scenes.scene_recording(result))
    labels = [m["updates"]["text"] for _, m in updates(payload, "/chaser/time", "SceneNodeUpdateMessage") if "text" in m["updates"]]
    assert created(payload, "/chaser/time")["props"]["text"] == "t = 0.00 orbits (0.000 d)"
    assert labels[-1] == f"t = 3.00 orbits ({3 * period / 86400:.3f} d)"
