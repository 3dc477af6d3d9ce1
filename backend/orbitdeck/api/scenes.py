"""3-D scene recordings (``.viser`` files) of job results, played back by viser's own client.

``scene_recording(result)`` builds the scene on a throw-away :class:`viser.ViserServer`
(loopback, free port, no browser), records it with ``get_scene_serializer()`` and returns
the bytes that ``/vendor/viser/index.html?playbackPath=...`` plays back without a live
Python session (issue 6 §4).

Lunar results (kinds ``propagate`` and ``control``) are drawn in megametres (1 unit = 1000 km)
in the mean selenographic (rotating) frame: the Moon (R = 1737.4 km) with a 30° latitude /
longitude grid and the selenographic axes, the orbit trail coloured by thrust magnitude (or
time), thrust vectors along the path, Earth and Sun directions and an animated spacecraft
marker with its current revolution and a label giving mission time. Long runs draw an evenly
spaced subset of whole revolutions (split at ascending nodes), each smoothed between output
samples by cubic Hermite interpolation on position and velocity, within ~3000 points. The inertial-frame trail is recorded too (hidden; toggle
it in the viewer's scene tree). Formation results are drawn in the Clohessy-Wiltshire frame
(x radial, y along-track, z cross-track; Arnot & McInnes), scaled so the relative orbit
spans a few units, with the grid cell size stated in metres.
"""

from __future__ import annotations

import contextlib
import math
import threading

import numpy as np

from orbitdeck.api.scene_lighting import add_lighting

MOON_RADIUS_KM = 1737.4
KM_PER_UNIT = 1000.0  # lunar scenes are drawn in megametres
MAX_TRAIL_POINTS = 3000
MAX_ARROWS = 120
POINTS_PER_REVOLUTION = 64  # drawn points per revolution of a lunar trail
ANIMATION_FRAMES = 240
FRAME_SECONDS = 0.1  # 240 frames -> a 24 s loop in the viewer

_VIRIDIS = np.array(
    [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float
)
_QUIET_LOCK = threading.Lock()


def scene_recording(result: dict) -> bytes:
    """The ``.viser`` recording of a job result (lunar orbit or CW formation)."""
    if "r_rel_m" in result:
        builder = _formation_scene
    elif "r_rotating_km" in result or "r_inertial_km" in result:
        builder = _lunar_scene
    else:
        raise ValueError("result has neither r_rotating_km/r_inertial_km (lunar) nor r_rel_m (formation)")
    server = _start_server()
    try:
        return builder(server, result)
    finally:
        with _quiet():
            server.stop()


# --- helpers -------------------------------------------------------------------------------


@contextlib.contextmanager
def _quiet():
    """viser prints a banner through rich on start/stop; keep the service log clean."""
    import rich

    with _QUIET_LOCK:
        console = rich.get_console()
        was = console.quiet
        console.quiet = True
        try:
            yield
        finally:
            console.quiet = was


def _start_server():
    import viser

    with _quiet():
        return viser.ViserServer(host="127.0.0.1", port=0, verbose=False)


def downsample_indices(n: int, max_points: int = MAX_TRAIL_POINTS) -> np.ndarray:
    """At most ``max_points`` evenly spread indices into ``range(n)``, first and last kept."""
    if n <= max_points:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, max_points).round().astype(int))


def colormap(values: np.ndarray, vmin: float, vmax: float) -> np.ndarray:
    """Viridis-like uint8 colours for ``values`` scaled to ``[vmin, vmax]``."""
    span = vmax - vmin if vmax > vmin else 1.0
    x = np.clip((np.asarray(values, dtype=float) - vmin) / span, 0.0, 1.0) * (len(_VIRIDIS) - 1)
    lo = np.minimum(np.floor(x).astype(int), len(_VIRIDIS) - 2)
    frac = (x - lo)[:, None]
    return (_VIRIDIS[lo] * (1 - frac) + _VIRIDIS[lo + 1] * frac).astype(np.uint8)


def _segments(points: np.ndarray) -> np.ndarray:
    """Consecutive points as (N-1, 2, 3) line segments."""
    return np.stack([points[:-1], points[1:]], axis=1)


def _segment_colors(point_colors: np.ndarray) -> np.ndarray:
    return np.stack([point_colors[:-1], point_colors[1:]], axis=1)


def _array(result: dict, key: str, n: int | None = None) -> np.ndarray | None:
    value = result.get(key)
    if value is None:
        return None
    arr = np.asarray(value, dtype=float)
    if n is not None and (arr.ndim == 0 or arr.shape[0] != n):
        return None
    return arr


def _rtn_to_frame(u_rtn: np.ndarray, r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Radial / transverse / normal components to the frame of ``r`` and ``v``."""
    rhat = r / np.linalg.norm(r, axis=1, keepdims=True)
    h = np.cross(r, v)
    nhat = h / np.linalg.norm(h, axis=1, keepdims=True)
    that = np.cross(nhat, rhat)
    return u_rtn[:, :1] * rhat + u_rtn[:, 1:2] * that + u_rtn[:, 2:3] * nhat


def _arrow_indices(mag: np.ndarray, count: int) -> np.ndarray:
    idx = downsample_indices(len(mag), count)
    if mag.max(initial=0.0) <= 0.0:
        return idx[:0]
    return idx[mag[idx] > 0.01 * mag.max()]


def _format_time(t_s: float, span_s: float, period_s: float | None = None) -> str:
    """Mission time for the playback label: days for runs of a day or more, minutes for short arcs;
    with the target's orbit period (formations), target orbits first."""
    if period_s:
        days = f"{t_s / 86400.0:.3f} d" if span_s >= 86400.0 else f"{t_s / 60.0:.1f} min"
        return f"t = {t_s / period_s:.2f} orbits ({days})"
    if span_s >= 86400.0:
        return f"t = {t_s / 86400.0:.3f} d"
    return f"t = {t_s / 60.0:.1f} min"


# --- lunar scene ---------------------------------------------------------------------------


def _add_moon(scene) -> None:
    radius = MOON_RADIUS_KM / KM_PER_UNIT
    scene.add_icosphere("/moon/body", radius=radius, color=(168, 168, 160), subdivisions=5)
    lines = []
    lon = np.radians(np.linspace(0.0, 360.0, 145))
    for lat_deg in range(-60, 90, 30):  # parallels
        lat = math.radians(lat_deg)
        ring = radius * 1.002 * np.stack(
            [np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.full_like(lon, np.sin(lat))], axis=1
        )
        lines.append(_segments(ring))
    lat = np.radians(np.linspace(-90.0, 90.0, 73))
    for lon_deg in range(0, 360, 30):  # meridians
        lo = math.radians(lon_deg)
        arc = radius * 1.002 * np.stack(
            [np.cos(lat) * np.cos(lo), np.cos(lat) * np.sin(lo), np.sin(lat)], axis=1
        )
        lines.append(_segments(arc))
    scene.add_line_segments(
        "/moon/grid", np.concatenate(lines), colors=(90, 90, 96), thickness=1.0, thickness_units="screen"
    )
    axis_len = 1.45 * radius
    scene.add_arrows(
        "/moon/selenographic_axes",
        np.array([[[0, 0, 0], [axis_len, 0, 0]], [[0, 0, 0], [0, axis_len, 0]], [[0, 0, 0], [0, 0, axis_len]]]),
        colors=np.array([[220, 50, 47], [60, 160, 60], [38, 110, 210]]),
        shaft_radius=0.012,
        head_radius=0.04,
        head_length=0.1,
    )
    scene.add_label("/moon/label_x", "+X (0° E)", position=(axis_len * 1.05, 0, 0))
    scene.add_label("/moon/label_y", "+Y (90° E)", position=(0, axis_len * 1.05, 0))
    scene.add_label("/moon/label_z", "+Z (north pole)", position=(0, 0, axis_len * 1.05))


def revolution_ranges(z: np.ndarray) -> list[tuple[int, int]]:
    """Sample index ranges [i0, i1] of whole revolutions, split at ascending crossings of z = 0."""
    starts = np.nonzero((z[:-1] < 0.0) & (z[1:] >= 0.0))[0] + 1
    if len(starts) < 2:
        return [(0, len(z) - 1)]
    edges = [0, *starts.tolist(), len(z) - 1]
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def hermite_path(t: np.ndarray, r: np.ndarray, v: np.ndarray | None, sub: int) -> tuple[np.ndarray, np.ndarray]:
    """Points between samples by cubic Hermite interpolation on position and velocity, ``sub`` per interval.

    The output sampling of a long run can be a quarter revolution; positions and velocities at
    both ends of an interval give a curve with the orbit's own curvature (a display device only).
    """
    if sub <= 1 or v is None or len(t) < 2:
        return r, t
    s = (np.arange(sub) / sub)[None, :, None]
    dt = np.diff(t)[:, None, None]
    p0, p1, v0, v1 = r[:-1, None], r[1:, None], v[:-1, None] * dt, v[1:, None] * dt
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    pts = (h00 * p0 + h10 * v0 + h01 * p1 + h11 * v1).reshape(-1, 3)
    times = (t[:-1, None] + np.diff(t)[:, None] * s[..., 0]).ravel()
    return np.vstack([pts, r[-1:]]), np.append(times, t[-1])


def _trail_plan(t: np.ndarray, z: np.ndarray, budget: int = MAX_TRAIL_POINTS) -> tuple[list[tuple[int, int]], int, str]:
    """Which revolutions to draw, with how many Hermite sub-steps per sample interval, and a caption.

    Short runs draw every revolution; long ones an evenly spaced subset (first and last kept),
    so the orbit plane's evolution shows without drawing hundreds of overlapping loops.
    """
    revs = revolution_ranges(z)
    if len(revs) == 1:  # less than a revolution, or no node crossings
        n = len(t)
        if n > budget:
            return [(0, n - 1)], 0, f"{budget} of {n} samples drawn"
        return [(0, n - 1)], 1, "every sample drawn"
    per_rev = float(np.median([b - a for a, b in revs]))
    sub = int(min(16, max(1, math.ceil(POINTS_PER_REVOLUTION / per_rev))))
    keep = max(1, int(budget // (per_rev * sub)))
    if len(revs) > keep:
        chosen = sorted({int(k) for k in np.linspace(0, len(revs) - 1, keep).round()})
        caption = f"{len(chosen)} of {len(revs)} revolutions drawn (evenly spaced)"
        revs = [revs[k] for k in chosen]
    else:
        caption = f"all {len(revs)} revolutions drawn"
    return revs, sub, caption


def _trail_segments(t, r, v, revs, sub):
    """Line segments (and their times) of the chosen revolutions, each a separate polyline."""
    segs, times = [], []
    for a, b in revs:
        if sub == 0:  # one long arc without crossings: plain downsampling
            idx = downsample_indices(b - a + 1) + a
            pts, ts = r[idx], t[idx]
        else:
            pts, ts = hermite_path(t[a : b + 1], r[a : b + 1], None if v is None else v[a : b + 1], sub)
        segs.append(_segments(pts))
        times.append(0.5 * (ts[:-1] + ts[1:]))
    return np.concatenate(segs), np.concatenate(times)


CAMERA_FOV_RAD = 75.0 * math.pi / 180.0  # viser's default vertical field of view
CAMERA_OFFSET = 1.1  # camera distance from the look-at point [orbit radii]


def orbit_camera(r: np.ndarray, part_of_a_revolution: bool) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, look-at point) framed on the orbit rather than the whole Moon.

    The camera looks at a point of the orbit (the middle of a short arc, else the start), so the
    viewer's scroll-zoom, which closes in on the look-at point, ends at the orbit, above the
    surface, and never inside the Moon. It stands outside the orbit, above its plane and behind
    the spacecraft, ``CAMERA_OFFSET`` orbit radii away: the orbit's height above the surface shows
    instead of a ring hugging the Moon's limb.
    """
    target = r[len(r) // 2] if part_of_a_revolution else r[0]
    radius = float(np.linalg.norm(target))
    rhat = target / radius
    other = r[-1] if np.linalg.norm(np.cross(r[0], r[-1])) > 1e-9 * radius**2 else r[min(1, len(r) - 1)]
    normal = np.cross(r[0], other)
    if np.linalg.norm(normal) < 1e-12 * radius**2:  # radial motion only: any normal
        normal = np.cross(rhat, [0.0, 0.0, 1.0] if abs(rhat[2]) < 0.9 else [1.0, 0.0, 0.0])
    nhat = normal / np.linalg.norm(normal)
    behind = np.cross(nhat, rhat)  # along-track, backwards from the motion
    direction = 0.8 * rhat + 0.5 * nhat - 0.35 * behind
    return target + CAMERA_OFFSET * radius * direction / np.linalg.norm(direction), target


def screen_corner(position: np.ndarray, look_at: np.ndarray, up: np.ndarray, left: float, below: float) -> np.ndarray:
    """A point in the plane through ``look_at`` facing the camera, at fractions ``left`` and ``below``
    of the half-width and half-height of the initial view (labels anchored there read rightwards
    inside the view instead of running off its edge)."""
    forward = look_at - position
    dist = float(np.linalg.norm(forward))
    forward = forward / dist
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    half = dist * math.tan(CAMERA_FOV_RAD / 2.0)
    return look_at - left * 1.3 * half * right - below * half * true_up


def _lunar_scene(server, result: dict) -> bytes:
    t = np.asarray(result.get("t_s", []), dtype=float)
    n = len(t)
    if n < 2:
        raise ValueError("result has fewer than two samples; nothing to draw")
    scene = server.scene
    scene.set_up_direction("+z")
    _add_moon(scene)

    thrust = _array(result, "thrust_N", n)
    u_rtn = _array(result, "u_rtn_kms2", n)
    u_rot = _array(result, "u_rotating_kms2", n)
    frames = {}
    for frame in ("rotating", "inertial"):
        r = _array(result, f"r_{frame}_km", n)
        v = _array(result, f"v_{frame}_kms", n)
        if r is None:
            continue
        if frame == "rotating" and u_rot is not None:
            u = u_rot
        elif u_rtn is not None and v is not None:
            u = _rtn_to_frame(u_rtn, r, v)
        else:
            u = None
        frames[frame] = (r / KM_PER_UNIT, None if v is None else v / KM_PER_UNIT, u)
    shown = "rotating" if "rotating" in frames else "inertial"
    revs, sub, caption = _trail_plan(t, frames[shown][0][:, 2])

    powered = thrust is not None and thrust.max(initial=0.0) > 0.0
    if powered:
        color_of = lambda ts: colormap(np.interp(ts, t, thrust), 0.0, float(thrust.max()))  # noqa: E731
        legend = f"{caption}; colour: thrust 0 … {thrust.max():.4g} N"
    else:
        color_of = lambda ts: colormap(ts, float(t[0]), float(t[-1]))  # noqa: E731
        legend = f"{caption}; colour: time 0 … {(t[-1] - t[0]) / 86400.0:.2f} d"

    radius_max = 0.0
    for frame, (r, v, u) in frames.items():
        root = f"/{frame}_frame"
        scene.add_frame(root, show_axes=False, visible=frame == shown)
        segs, seg_t = _trail_segments(t, r, v, revs, sub)
        col = color_of(seg_t)
        scene.add_line_segments(
            f"{root}/trail", segs, colors=np.stack([col, col], axis=1), thickness=1.5, thickness_units="screen"
        )
        radius_max = max(radius_max, float(np.linalg.norm(r, axis=1).max()))
        if u is not None:
            in_revs = np.concatenate([np.arange(a, b + 1) for a, b in revs])
            mag = np.linalg.norm(u, axis=1)
            sel = in_revs[_arrow_indices(mag[in_revs], MAX_ARROWS)]
            if len(sel):
                length = 0.25 * mag[sel] / mag.max()
                tips = r[sel] + u[sel] / mag[sel, None] * length[:, None]
                scene.add_arrows(
                    f"{root}/thrust_vectors", np.stack([r[sel], tips], axis=1), colors=(230, 120, 20),
                    shaft_radius=0.006, head_radius=0.018, head_length=0.04,
                )
    position, look_at = orbit_camera(frames[shown][0], len(revs) == 1)
    scene.add_label("/legend", f"{legend}; red = current revolution",
                    position=tuple(screen_corner(position, look_at, np.array([0.0, 0.0, 1.0]), 0.95, 0.8)))

    body_arrows = {}
    if shown == "rotating":
        for name, key, color, length in (("earth", "earth_dir_rotating", (40, 120, 255), 3.4), ("sun", "sun_dir_rotating", (255, 190, 0), 3.0)):
            d = _array(result, key, n)
            if d is None:
                continue
            tip = d[0] * length
            arrow = scene.add_arrows(
                f"/{name}_direction", np.array([[[0.0, 0.0, 0.0], tip]]), colors=color,
                shaft_radius=0.02, head_radius=0.06, head_length=0.15,
            )
            label = scene.add_label(f"/{name}_label", f"{name.capitalize()} direction", position=tuple(tip * 1.04))
            body_arrows[name] = (arrow, label, d, length)

    shade = add_lighting(scene, result, n, KM_PER_UNIT, 2.5 * radius_max) if shown == "rotating" else None
    server.initial_camera.position = tuple(position)
    server.initial_camera.look_at = tuple(look_at)
    server.initial_camera.near = 0.002
    server.initial_camera.far = 50.0 * max(2.2 * radius_max, 4.5)

    r_anim, v_anim, u_anim = frames[shown]
    per_rev = int(np.median([b - a for a, b in revolution_ranges(r_anim[:, 2])])) if len(revs) > 1 else n
    serializer = server.get_scene_serializer()
    marker = scene.add_icosphere("/spacecraft", radius=0.035, color=(235, 40, 80), position=tuple(r_anim[0]))
    span_s = float(t[-1] - t[0])
    time_label = scene.add_label("/spacecraft/time", _format_time(0.0, span_s), position=(0.05, 0.0, 0.05))
    tail = scene.add_line_segments(
        "/current_revolution", _segments(r_anim[:2]), colors=(235, 40, 80), thickness=3.0, thickness_units="screen"
    )
    thrust_arrow = None
    if u_anim is not None:
        thrust_arrow = scene.add_arrows(
            "/spacecraft_thrust", np.zeros((1, 2, 3)), colors=(255, 80, 40),
            shaft_radius=0.01, head_radius=0.03, head_length=0.06,
        )
    u_max = float(np.linalg.norm(u_anim, axis=1).max()) if u_anim is not None else 0.0
    for k in downsample_indices(n, ANIMATION_FRAMES):
        marker.position = tuple(r_anim[k])
        text = _format_time(t[k] - t[0], span_s)
        if thrust is not None:
            text += f"   |F| = {thrust[k]:.4f} N"
        time_label.text = text
        a = max(0, k - per_rev)
        if k > a:
            pts, _ = hermite_path(t[a : k + 1], r_anim[a : k + 1], None if v_anim is None else v_anim[a : k + 1], max(sub, 1))
            tail.points = _segments(pts).astype(np.float32)
        if thrust_arrow is not None and u_max > 0.0:
            tip = r_anim[k] + u_anim[k] / u_max * 0.4
            thrust_arrow.points = np.array([[r_anim[k], tip]], dtype=np.float32)
        for arrow, label, d, length in body_arrows.values():
            tip = d[k] * length
            arrow.points = np.array([[[0.0, 0.0, 0.0], tip]], dtype=np.float32)
            label.position = tuple(tip * 1.04)
        if shade is not None:
            shade(k)
        serializer.insert_sleep(FRAME_SECONDS)
    return serializer.serialize()


# --- formation scene -------------------------------------------------------------------------


def _nice_step(length: float) -> float:
    """1, 2 or 5 times a power of ten near ``length / 4`` (a grid cell)."""
    raw = max(length / 4.0, 1e-9)
    power = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * power:
            return m * power
    return 10.0 * power


def _formation_scene(server, result: dict) -> bytes:
    t_s = np.asarray(result.get("t_s", []), dtype=float)
    n = len(t_s)
    if n < 2:
        raise ValueError("result has fewer than two samples; nothing to draw")
    idx = downsample_indices(n)
    t = t_s[idx]
    r_m = np.asarray(result["r_rel_m"], dtype=float)[idx]
    extent_m = max(float(np.abs(r_m).max()), 1e-6)
    scale = 2.0 / extent_m  # scene units per metre: the orbit spans about +-2 units
    r = r_m * scale
    scene = server.scene
    scene.set_up_direction("+z")

    cell_m = _nice_step(2.0 * extent_m)
    scene.add_grid(
        "/cw_grid", width=4.4, height=4.4, plane="xy", cell_size=cell_m * scale, section_size=5 * cell_m * scale,
        cell_color=(210, 210, 210), section_color=(150, 150, 150),
    )
    axis_len = 2.4
    scene.add_arrows(
        "/cw_axes",
        np.array([[[0, 0, 0], [axis_len, 0, 0]], [[0, 0, 0], [0, axis_len, 0]], [[0, 0, 0], [0, 0, axis_len]]]),
        colors=np.array([[220, 50, 47], [60, 160, 60], [38, 110, 210]]),
        shaft_radius=0.01, head_radius=0.035, head_length=0.09,
    )
    scene.add_label("/cw_label_x", "x radial", position=(axis_len * 1.04, 0, 0))
    scene.add_label("/cw_label_y", "y along-track", position=(0, axis_len * 1.04, 0))
    scene.add_label("/cw_label_z", "z cross-track", position=(0, 0, axis_len * 1.04))
    scene.add_box("/target", dimensions=(0.12, 0.12, 0.12), color=(200, 200, 210))
    scene.add_label("/target_label", "target (CW origin)", position=(0.1, 0.1, 0.1))

    a_mag = _array(result, "a_mag_ms2", n)
    a_cmd = _array(result, "a_cmd_ms2", n)
    a_mag = a_mag[idx] if a_mag is not None else None
    a_cmd = a_cmd[idx] if a_cmd is not None else None
    if a_mag is not None and a_mag.max(initial=0.0) > 0.0:
        colors = colormap(a_mag, 0.0, float(a_mag.max()))
        legend = f"trail colour: |a| 0 … {a_mag.max():.4g} m/s² (viridis); grid cell = {cell_m:g} m"
    else:
        colors = colormap(t, float(t[0]), float(t[-1]))
        legend = (f"trail colour: time 0 … {_format_time(t[-1], t[-1])[4:]} (viridis); grid cell = {cell_m:g} m")
    scene.add_line_segments(
        "/chaser_trail", _segments(r), colors=_segment_colors(colors), thickness=2.5, thickness_units="screen"
    )
    scene.add_label("/legend", legend, position=(0, 0, -2.2))
    a_max = 0.0
    if a_cmd is not None:
        mag = np.linalg.norm(a_cmd, axis=1)
        a_max = float(mag.max(initial=0.0))
        sel = _arrow_indices(mag, MAX_ARROWS)
        if len(sel):
            tips = r[sel] + a_cmd[sel] / a_max * 0.35
            scene.add_arrows(
                "/thrust_vectors", np.stack([r[sel], tips], axis=1), colors=(230, 120, 20),
                shaft_radius=0.006, head_radius=0.02, head_length=0.045,
            )
    sun = _array(result, "sun_dir", n)
    sun = sun[idx] if sun is not None else None
    sun_arrow = sun_label = None
    if sun is not None:
        sun_arrow = scene.add_arrows(
            "/sun_direction", np.array([[[0.0, 0.0, 0.0], sun[0] * 2.0]]), colors=(255, 190, 0),
            shaft_radius=0.015, head_radius=0.05, head_length=0.12,
        )
        sun_label = scene.add_label("/sun_label", "Sun", position=tuple(sun[0] * 2.1))

    server.initial_camera.position = (4.0, -4.0, 3.0)
    server.initial_camera.look_at = (0.0, 0.0, 0.0)
    serializer = server.get_scene_serializer()
    marker = scene.add_icosphere("/chaser", radius=0.05, color=(255, 255, 255), position=tuple(r[0]))
    period = (result.get("orbit") or {}).get("period_s")
    period = float(period) if isinstance(period, (int, float)) and period > 0 else None
    time_label = scene.add_label("/chaser/time", _format_time(t[0], t[-1], period), position=(0.06, 0.0, 0.06))
    for k in downsample_indices(len(t), ANIMATION_FRAMES):
        marker.position = tuple(r[k])
        text = _format_time(t[k], t[-1], period)
        if a_mag is not None:
            text += f"   |a| = {a_mag[k]:.3g} m/s²"
        time_label.text = text
        if sun_arrow is not None:
            sun_arrow.points = np.array([[[0.0, 0.0, 0.0], sun[k] * 2.0]], dtype=np.float32)
            sun_label.position = tuple(sun[k] * 2.1)
        serializer.insert_sleep(FRAME_SECONDS)
    return serializer.serialize()
