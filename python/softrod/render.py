"""A small software renderer for ``render_mode="rgb_array"``: the rod's centre line drawn as a
tube of its node chain in two orthographic views (front: x-z, side: y-z), the target as a red
cross, the tip as a blue dot. numpy only, no display needed."""

from __future__ import annotations

import numpy as np

SIZE = 256  # pixels per view


def _disc(img: np.ndarray, cx: float, cy: float, r: float, color) -> None:
    h, w, _ = img.shape
    x0, x1 = max(int(cx - r), 0), min(int(cx + r) + 1, w)
    y0, y1 = max(int(cy - r), 0), min(int(cy + r) + 1, h)
    if x0 >= x1 or y0 >= y1:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1]
    mask = (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
    img[y0:y1, x0:x1][mask] = color


def _polyline(img, pts, r, color) -> None:
    for a, b in zip(pts[:-1], pts[1:]):
        n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1])) / max(r / 2, 0.5)) + 1
        for t in np.linspace(0.0, 1.0, n + 1):
            _disc(img, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), r, color)


def render_rod(positions: np.ndarray, target: np.ndarray, length: float, info: dict) -> np.ndarray:
    """(SIZE, 2 SIZE, 3) uint8: front view (x right, z up) | side view (y right, z up)."""
    img = np.full((SIZE, 2 * SIZE, 3), 255, dtype=np.uint8)
    img[:, SIZE - 1 : SIZE + 1] = 200
    half = 0.75 * length  # the view spans [-0.75 L, 0.75 L] across, [-0.25 L, 1.25 L] up
    scale = SIZE / (2 * half)
    base = positions[0]

    def to_px(p, axis, view):
        u = (p[axis] - base[axis] + half) * scale + view * SIZE
        v = SIZE - (p[2] - base[2] + 0.25 * length) * scale
        return u, v

    radius_px = max(2.0, 0.09 * length * scale)  # the thesis rod: 9 mm radius on 100 mm
    for view, axis in ((0, 0), (1, 1)):
        pts = [to_px(p, axis, view) for p in positions]
        _polyline(img, pts, radius_px, (90, 160, 90))
        _polyline(img, pts, 1.0, (20, 80, 20))
        tu, tv = to_px(target, axis, view)
        for d in range(-6, 7):
            _disc(img, tu + d, tv + d, 1.2, (220, 30, 30))
            _disc(img, tu + d, tv - d, 1.2, (220, 30, 30))
        u, v = pts[-1]
        _disc(img, u, v, 3.0, (30, 60, 220))
    err = info.get("tip_error") if info else None
    if err is not None and np.isfinite(err):
        # A bar along the bottom: its length is the tip error on a 0-20 mm scale.
        frac = min(float(err) / 0.02, 1.0)
        img[-6:-2, 4 : 4 + int(frac * (2 * SIZE - 8)) + 1] = (220, 30, 30)
    return img
