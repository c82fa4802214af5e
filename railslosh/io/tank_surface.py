"""The tank's walls as a triangulated surface (``fields/tank.vtp``, file frame z up as the
liquid fields; see io/fields.py): the shell (a surface of revolution of the cylinder's profile
with its dished or flat heads, or the box's six faces) and every baffle plate, drawn at its
mid-plane with its opening cut out. Cell array ``part``: 0 the shell, i + 1 baffle i."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..tank.heads import conic_rho
from .vtk_xml import write_poly_data

N_AROUND = 96  # points around the circumference
N_HEAD = 16  # profile points per dished-head piece


class _Mesh:
    def __init__(self) -> None:
        self.pts: list[np.ndarray] = []
        self.tris: list[np.ndarray] = []
        self.part: list[np.ndarray] = []
        self.n = 0

    def add(self, pts: np.ndarray, tris: np.ndarray, part: int) -> None:
        self.pts.append(np.asarray(pts, float))
        self.tris.append(np.asarray(tris, np.int64) + self.n)
        self.part.append(np.full(len(tris), part))
        self.n += len(pts)

    def fan(self, x: float, yz: np.ndarray, part: int) -> None:
        """A convex polygon (M, 2) in the plane x, fanned from its vertex mean."""
        c = yz.mean(axis=0)
        m = len(yz)
        pts = np.column_stack([np.full(m + 1, x), np.vstack([c, yz])])
        i = np.arange(m)
        self.add(pts, np.column_stack([np.zeros(m, int), 1 + i, 1 + (i + 1) % m]), part)

    def strip(self, a: np.ndarray, b: np.ndarray, part: int, closed: bool = True) -> None:
        """Quads between two rings of 3-D points (M, 3) (a ring of one point: a fan); a ring
        counter-clockwise about +x with ``b`` ahead of ``a`` gives outward (radial) normals."""
        if len(a) == 1 or len(b) == 1:
            tip, ring, flip = (a, b, True) if len(a) == 1 else (b, a, False)
            m = len(ring)
            i = np.arange(m if closed else m - 1)
            t = np.column_stack([np.zeros(len(i), int), 1 + i, 1 + (i + 1) % m])
            self.add(np.vstack([tip, ring]), t[:, [0, 2, 1]] if flip else t, part)
            return
        m = len(a)
        i = np.arange(m if closed else m - 1)
        j = (i + 1) % m
        t = np.vstack([np.column_stack([i, j, m + i]), np.column_stack([j, m + j, m + i])])
        self.add(np.vstack([a, b]), t, part)


def _profile(tank) -> list[tuple[float, float]]:
    """(x, r) of the cylinder's wall from the rear tip to the front tip."""
    half = 0.5 * tank.length
    head = []
    if tank.head is not None:
        for x0, x1, conic in tank.head.pieces:
            xi = x0 + (x1 - x0) * 0.5 * (1 - np.cos(np.linspace(0, np.pi, N_HEAD)))
            head += list(zip(xi, conic_rho(conic, xi), strict=True))
        head.sort()
        tol = 1e-9 * tank.radius  # a piece's last point is the next one's first: one ring there, not
        head = [q for k, q in enumerate(head) if k == 0 or q[0] - head[k - 1][0] > tol]  # two of zero width
    rear = [(-half - xi, r) for xi, r in reversed(head)] or [(-half, tank.radius)]
    front = [(half + xi, r) for xi, r in head] or [(half, tank.radius)]
    return rear + front


def _cylinder(mesh: _Mesh, tank) -> None:
    t = np.linspace(0, 2 * np.pi, N_AROUND, endpoint=False)
    ring = np.column_stack([np.cos(t), np.sin(t)])
    prof = _profile(tank)
    tip = 1e-6 * tank.radius  # a head's apex: the conic's r there is sqrt round-off (1.5e-8 m), not a ring
    rings = [np.array([[x, 0.0, 0.0]]) if r <= tip else np.column_stack([np.full(N_AROUND, x), r * ring])
             for x, r in prof]
    for a, b in zip(rings[:-1], rings[1:], strict=True):
        mesh.strip(a, b, 0)
    for (x, r), sign in ((prof[0], -1), (prof[-1], 1)):  # outward: -x at the rear, +x at the front
        if r > tip:  # a flat end
            mesh.fan(x, r * ring[::sign], 0)


def _box(mesh: _Mesh, lo: np.ndarray, hi: np.ndarray) -> None:
    for d in range(3):
        e1, e2 = (d + 1) % 3, (d + 2) % 3
        for v in (lo[d], hi[d]):
            q = np.zeros((4, 3))
            q[:, d] = v
            q[:, e1] = [lo[e1], hi[e1], hi[e1], lo[e1]]
            q[:, e2] = [lo[e2], lo[e2], hi[e2], hi[e2]]
            mesh.add(q, [[0, 1, 2], [0, 2, 3]] if v == hi[d] else [[0, 2, 1], [0, 3, 2]], 0)  # outward


def _outline(tank, t: np.ndarray) -> np.ndarray:
    """(y, z) of the shell's section along the rays at angles t (from +y towards +z)."""
    if hasattr(tank, "radius"):
        return tank.radius * np.column_stack([np.cos(t), np.sin(t)])
    lo, hi = tank.bounds()
    w, h = hi[1], hi[2]
    with np.errstate(divide="ignore"):
        s = np.minimum(w / np.abs(np.cos(t)), h / np.abs(np.sin(t)))
    return s[:, None] * np.column_stack([np.cos(t), np.sin(t)])


def _plate(mesh: _Mesh, tank, p, part: int) -> None:
    """Baffle ``p`` at its mid-plane: the shell's section less the opening (circle: an annulus,
    segment: the part above the segment's chord, none: the whole section)."""
    t = np.linspace(0, 2 * np.pi, N_AROUND, endpoint=False)
    if not hasattr(tank, "radius"):
        lo, hi = tank.bounds()
        corners = np.arctan2([hi[2], hi[2], lo[2], lo[2]], [hi[1], lo[1], lo[1], hi[1]]) % (2 * np.pi)
        t = np.unique(np.concatenate([t, corners]))
    if p.kind == "circle" and p.size > 0:
        inner = p.size * np.column_stack([np.cos(t), np.sin(t)])
        outer = _outline(tank, t)
        mesh.strip(np.column_stack([np.full(len(t), p.x), inner]), np.column_stack([np.full(len(t), p.x), outer]), part)
        return
    if p.kind == "segment" and p.size > 0:
        zc = p.rect[2]  # the opening is z >= zc (the bottom, z down); the plate z <= zc
        if hasattr(tank, "radius"):
            t1 = float(np.arcsin(np.clip(zc / tank.radius, -1, 1)))
            ta = np.linspace(np.pi - t1, 2 * np.pi + t1, N_AROUND)
            mesh.fan(p.x, tank.radius * np.column_stack([np.cos(ta), np.sin(ta)]), part)
        else:
            lo, hi = tank.bounds()
            mesh.fan(p.x, np.array([[lo[1], lo[2]], [hi[1], lo[2]], [hi[1], zc], [lo[1], zc]]), part)
        return
    mesh.fan(p.x, _outline(tank, t), part)


def tank_surface(tank) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points (N, 3), triangles (M, 3), part (M,)) of a CylinderTank or BoxTank, tank frame."""
    mesh = _Mesh()
    if hasattr(tank, "radius"):
        _cylinder(mesh, tank)
    else:
        lo, hi = tank.bounds()
        _box(mesh, lo, hi)
    for p in tank.plates:
        _plate(mesh, tank, p, p.index + 1)
    return np.vstack(mesh.pts), np.vstack(mesh.tris), np.concatenate(mesh.part)


def write_tank_surface(path: Path, tank) -> None:
    """``tank.vtp`` of a TankShape (or a TankConfig, built first), in the file frame (z up)."""
    from ..scenario import TankConfig

    if isinstance(tank, TankConfig):
        from ..tank import build_tank

        tank = build_tank(tank)
    pts, tris, part = tank_surface(tank)
    write_poly_data(path, pts * np.array([1.0, -1.0, -1.0]), tris, {"part": part})
