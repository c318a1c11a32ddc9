"""Helpers of the GUI tests: images as arrays, projecting particles to pixels, waiting."""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CUBE = ROOT / "projects" / "mca_cube_rest.json"


def image_array(qimage) -> np.ndarray:
    """QImage -> (h, w, 3) uint8."""
    from chipsim.render.offscreen import from_qimage
    return from_qimage(qimage)


def read_png(path) -> np.ndarray:
    from PySide6.QtGui import QImage
    img = QImage(str(path))
    assert not img.isNull(), f"{path} is not a readable image"
    return image_array(img)


def project(camera, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (column, row from the top) of world points (n, 3)."""
    view = camera.view_matrix()
    proj = camera.projection_matrix(width / height)
    p = np.c_[points, np.ones(len(points))] @ (proj @ view).T
    ndc = p[:, :3] / p[:, 3:4]
    col = (ndc[:, 0] + 1.0) * 0.5 * width
    row = (1.0 - ndc[:, 1]) * 0.5 * height
    return np.c_[col, row]


def background_rgb(settings) -> np.ndarray:
    return np.round(np.array(settings.background) * 255).astype(int)


def nonbackground(img: np.ndarray, settings, tol: int = 3) -> np.ndarray:
    """Boolean mask of pixels that differ from the background colour."""
    return np.abs(img.astype(int) - background_rgb(settings)).max(axis=2) > tol


def fraction_of(img: np.ndarray, rgb, mask=None, tol: int = 1) -> float:
    """Fraction of (masked) pixels equal to ``rgb`` within ``tol`` per channel."""
    hit = np.abs(img.astype(int) - np.asarray(rgb, int)).max(axis=2) <= tol
    if mask is None:
        return float(hit.mean())
    return float(hit[mask].mean()) if mask.any() else 0.0


def wait_loaded(qtbot, win, source, timeout=60000):
    with qtbot.waitSignal(win.project_loaded, timeout=timeout) as blocker:
        win.open_project(source)
    return blocker.args[0]


def run_steps(qtbot, win, n, timeout=60000):
    with qtbot.waitSignal(win.steps_finished, timeout=timeout):
        win.run_steps(n)
    qtbot.waitUntil(lambda: win.snapshot is not None and not win._running, timeout=timeout)
    return win.snapshot


def reference_discs(camera, positions: np.ndarray, radii: np.ndarray, width: int,
                    height: int) -> np.ndarray:
    """A CPU reference of what the sprites cover: (h, w) int particle ids, -1 for background.

    Each particle is a disc of diameter D = 2 r f (H / 2) / (-z_eye) (chipsim.render.camera)
    around its projected centre; a pixel belongs to the disc if its centre is inside; nearer
    discs cover farther ones (painted back to front). Independent of the GL code.
    """
    view = camera.view_matrix()
    eye = np.c_[positions, np.ones(len(positions))] @ view.T
    depth = -eye[:, 2]
    pix = project(camera, positions, width, height)
    diam = 2.0 * radii * camera.focal() * 0.5 * height / depth
    ids = np.full((height, width), -1, np.int64)
    order = np.argsort(-(depth - radii), kind="stable")      # farthest front point first
    for i in order:
        cx, cy, r = pix[i, 0], pix[i, 1], 0.5 * diam[i]
        x0, x1 = max(int(cx - r) - 1, 0), min(int(cx + r) + 2, width)
        y0, y1 = max(int(cy - r) - 1, 0), min(int(cy + r) + 2, height)
        if x0 >= x1 or y0 >= y1:
            continue
        xs = np.arange(x0, x1) + 0.5
        ys = np.arange(y0, y1) + 0.5
        inside = (xs[None, :] - cx) ** 2 + (ys[:, None] - cy) ** 2 <= r * r
        ids[y0:y1, x0:x1][inside] = i
    return ids


def mean_colour_by_height(img: np.ndarray, ids: np.ndarray, y: np.ndarray, region=None):
    """Mean RGB of the pixels of the particles in the top and in the bottom tenth of the
    height range."""
    covered = ids >= 0
    if region is not None:
        covered &= region
    heights = y[ids[covered]]
    top = heights >= y.min() + 0.9 * (y.max() - y.min())
    low = heights <= y.min() + 0.1 * (y.max() - y.min())
    assert top.sum() > 20 and low.sum() > 20
    rgb = img[covered].astype(float)
    return rgb[top].mean(axis=0), rgb[low].mean(axis=0)
