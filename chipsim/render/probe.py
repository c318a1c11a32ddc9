"""Probe: which particle is under a pixel, and its values (issue 16). Pure numpy, no Qt.

``pick(data, camera, width, height, col, row)`` finds the drawn particle whose disc covers the
pixel, the nearest to the eye where discs overlap. A particle of radius ``r`` at eye depth
``z = -z_eye`` is drawn as a disc of diameter ``D = 2 r f (H / 2) / z`` around its projected
centre (``chipsim.render.camera``; both renderers draw that size), so the test is
``|pixel - centre| <= D / 2``. ``probe_rows(snapshot, i)`` lists what the particle carries:
identity, position, velocity, and every scalar attribute of the run with its unit.
"""

from __future__ import annotations

import numpy as np


def project_points(camera, points: np.ndarray, width: int, height: int):
    """(pixels (n, 2) as column and row from the top, eye depths (n,)) of world points."""
    view = camera.view_matrix()
    proj = camera.projection_matrix(width / max(height, 1))
    hom = np.c_[np.asarray(points, np.float64), np.ones(len(points))]
    eye = hom @ view.T
    clip = eye @ proj.T
    w = np.where(np.abs(clip[:, 3]) > 1e-300, clip[:, 3], 1e-300)
    col = (clip[:, 0] / w + 1.0) * 0.5 * width
    row = (1.0 - clip[:, 1] / w) * 0.5 * height
    return np.c_[col, row], -eye[:, 2]


def pick(data, camera, width: int, height: int, col: float, row: float) -> int | None:
    """The snapshot index of the particle drawn at pixel (col, row), or None.

    ``data``: the frame's :class:`~chipsim.render.scene.RenderData` (its ``index`` maps drawn
    particles to the snapshot); ``width``, ``height``: the view in the same pixels as
    (col, row)."""
    if data is None or data.count == 0 or not data.spheres:
        return None
    pix, depth = project_points(camera, data.positions, width, height)
    front = depth > 0
    radius = 0.5 * 2.0 * data.radius.astype(np.float64) * camera.focal() * 0.5 * height / \
        np.where(front, depth, 1.0)
    d2 = (pix[:, 0] - col) ** 2 + (pix[:, 1] - row) ** 2
    hit = front & (d2 <= np.maximum(radius, 0.5) ** 2)
    if not hit.any():
        return None
    k = np.flatnonzero(hit)
    # the front of each sphere: its centre depth minus the radius [m]
    best = k[np.argmin(depth[k] - data.radius[k])]
    return int(data.index[best]) if data.index.size else int(best)


def _fmt(value: float, unit: str) -> str:
    text = f"{value:.4g}"
    return f"{text} {unit}" if unit else text


def probe_rows(snapshot, i: int) -> list[tuple[str, str]]:
    """(name, value with unit) rows of particle ``i`` of ``snapshot``."""
    from chipsim.render.labels import attribute_label
    rows = [("particle", f"#{int(snapshot.id[i])} (index {i})"),
            ("material", str(snapshot.material_names[int(snapshot.material[i])])),
            ("body", str(int(snapshot.body[i]))
             + (" (fixed)" if snapshot.fixed[i] else "")
             + (" (boundary)" if snapshot.boundary[i] else ""))]
    p = snapshot.positions3()[i]
    d = snapshot.dim
    rows.append(("position", "(" + ", ".join(f"{1e3 * c:.5g}" for c in p[:d]) + ") mm"))
    v = snapshot.vector("velocity")[i]
    rows.append(("velocity", "(" + ", ".join(f"{c:.4g}" for c in v[:d]) + ") m/s"))
    for name in snapshot.attributes():
        if name in ("material", "velocity", "height"):
            continue
        try:
            value = float(snapshot.scalar(name)[i])
        except Exception:                                   # noqa: BLE001 (odd extra array)
            continue
        label, unit = attribute_label(snapshot, name)
        if snapshot.kind(name) == "vector":
            label = f"|{label}|"
        rows.append((label, _fmt(value, unit)))
    return rows


def distance_text(a: np.ndarray, b: np.ndarray) -> str:
    """'distance 1.234 mm (dx, dy, dz) mm' between two points (3,) [m]."""
    d = np.asarray(b, np.float64) - np.asarray(a, np.float64)
    return (f"distance {1e3 * float(np.linalg.norm(d)):.5g} mm ("
            + ", ".join(f"{1e3 * c:.4g}" for c in d) + ") mm")
