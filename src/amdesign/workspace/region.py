"""The application-space region: where, on a joint-space grid, every constraint holds.

For a yaw + planar chain (or any chain whose joints all turn about body y) the grid runs
over the free joints and the tool pitch within the orientation tolerance of the wall
normal, the last joint solved; for any other chain of up to
:data:`~amdesign.workspace.appspace.GRID_MAX_JOINTS` joints over the whole joint box,
projected on X-Z. A cell whose corners all satisfy the
:class:`~amdesign.workspace.appspace.Constraints` is in the region; the region is the
union of those cells (:mod:`amdesign.workspace.cells`), its boundary cells refined for the
area and its error bound (:mod:`amdesign.workspace.region_area`). Lengths in m, angles in
rad, body frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely

from amdesign.robot import Robot
from amdesign.workspace.appspace import GRID_MAX_JOINTS, WALL_NORMAL, Constraints
from amdesign.workspace.cells import cells_union
from amdesign.workspace.geometry import joint_axes_world
from amdesign.workspace.region_area import RegionArea, region_area

BAND_MAX_DIMS = 3
"""Most grid dimensions of a pitch band grid (free joints + the pitch): a cell of a k-D
grid has 2^k corners, and the cells' union is costly beyond 3-D. A chain with more free
joints takes its region from the samples (as a joint-box grid beyond
:data:`~amdesign.workspace.appspace.GRID_MAX_JOINTS` joints does)."""
BAND_CORNERS = 500_000
"""Most corner configurations of a pitch band grid (per sheet; three sheets at most): the
grid's arrays stay under about 0.2 GB for any chain."""


def pitch_parametrisation(robot: Robot, fixed: dict[int, float]):
    """For chains whose moving joints (those not in ``fixed``) all turn about body ±y:
    (free joint indices, solved joint index, phi0, signs) such that the tool pitch is
    ``phi0 + sum(signs * q)`` (rad); None for any other chain."""
    q = np.zeros(robot.nq)
    for i, v in fixed.items():
        q[i] = v
    _, axes, revolute = joint_axes_world(robot, q)
    moving = [i for i in range(robot.nq) if i not in fixed]
    if len(moving) < 2 or not all(revolute[i] and abs(abs(axes[i][1]) - 1) < 1e-5
                                  for i in moving):
        return None
    R = np.asarray(robot.ee_placement(q).rotation)
    if abs(R[1, 0]) > 1e-5:
        return None
    phi0 = math.atan2(R[2, 0], R[0, 0])
    signs = np.zeros(robot.nq)
    for i in moving:
        signs[i] = -np.sign(axes[i][1])
    return moving[:-1], moving[-1], phi0, signs


def band_grid(robot: Robot, fixed: dict[int, float], tol: float, cells: int,
              band_cells: int, center: float = 0.0) -> np.ndarray | None:
    """Corner configurations (*grid, nq) that keep the tool pitch (body frame) in
    [center - tol, center + tol]: a grid over the free joints and the pitch, the last
    moving joint solved; None if not applicable.
    Each pitch offset by 2 pi k that meets the solved joint's range is its own sheet."""
    par = pitch_parametrisation(robot, fixed)
    if par is None:
        return None
    free, solved, phi0, signs = par
    if len(free) + 1 > BAND_MAX_DIMS:
        return None
    lo, hi = robot.q_lower, robot.q_upper
    # at most BAND_CORNERS corners: the free joints' axes are thinned when they would
    # exceed it (one free joint keeps ``cells``; two keep 193 x 193 x 13 at the defaults)
    per_axis = int((BAND_CORNERS / (band_cells + 1)) ** (1.0 / len(free)) + 1e-9) - 1
    cells = max(2, min(cells, per_axis))
    axes = [np.linspace(lo[i], hi[i], cells + 1) for i in free]
    axes.append(np.linspace(center - tol, center + tol, band_cells + 1))
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    sheets = []
    for k in (-1, 0, 1):
        Q = np.zeros(G.shape[:-1] + (robot.nq,))
        for i, v in fixed.items():
            Q[..., i] = v
        s_free = np.zeros(G.shape[:-1])
        for n, i in enumerate(free):
            Q[..., i] = G[..., n]
            s_free += signs[i] * G[..., n]
        Q[..., solved] = (G[..., -1] + 2.0 * math.pi * k - phi0 - s_free) / signs[solved]
        qs = Q[..., solved]
        if np.any((qs >= lo[solved]) & (qs <= hi[solved])):
            sheets.append(Q)
    return np.stack(sheets) if sheets else None


@dataclass(frozen=True)
class Region:
    """The application space found on a joint-space grid: its X-Z region (shapely, m),
    the grid configurations that satisfy every constraint (M, nq) rad and their ee
    positions (M, 3) m; its area ``area_m2`` within ``± area_error_m2`` m² (None: no
    bound, e.g. a region of sampled points)."""

    section: object
    configs: np.ndarray
    positions: np.ndarray
    method: str
    area_m2: float = 0.0
    area_error_m2: float | None = None


def application_region(robot: Robot, engine, cons: Constraints, yaw_planar: bool,
                       cells: int = 192, band_cells: int = 12, budget: int = 9216) -> Region:
    """The X-Z application region from grid cells whose corners all satisfy every constraint.

    yaw+planar chains: base yaw 0, a grid over joint 2 and the tool pitch within the
    tolerance of the wall normal's elevation in body axes (tool axis = ee x) with joint 3
    solved (the band is resolved however narrow the tolerance). Other chains
    whose joints all turn about body y: the same with the last joint solved. Any other
    chain: a grid over the whole joint box (``budget`` cells), projected on X-Z.
    """
    return region_grid(robot, engine, cons, yaw_planar, cells, band_cells, budget).region()


@dataclass(frozen=True)
class RegionGrid:
    """:func:`application_region` before the union of its cells: per grid sheet the X-Z
    images of the corners (*g, 2) m and which corners hold (*g,), and the valid corner
    configurations (M, nq) rad with their ee positions (M, 3) m. :meth:`region` unites
    the cells (the costly part, so a caller that needs only the configurations skips it).
    ``corners``: per sheet the corner configurations (*g, nq) rad; ``test(Q)``: the X-Z
    images (N, 2) m of configurations (N, nq) and whether they hold (N,), the constraints
    the grid was tested with (:attr:`area` refines the boundary cells with it)."""

    sheets: tuple
    configs: np.ndarray
    positions: np.ndarray
    method: str
    corners: tuple = ()
    test: Callable | None = field(default=None, compare=False, repr=False)

    def section(self):
        """The X-Z region (shapely, m): the union of the valid cells of every sheet."""
        if not self.sheets:
            return shapely.Polygon()
        parts = [cells_union(P2, ok) for P2, ok in self.sheets]
        return shapely.make_valid(shapely.union_all(parts))

    @cached_property
    def area(self) -> RegionArea:
        """The region at sub-cell resolution, its area and error bound (computed once)."""
        return region_area(self)

    def region(self) -> Region:
        """The :class:`Region`: the section refined at the boundary, its area and bound,
        with the valid configurations."""
        a = self.area
        return Region(a.section, self.configs, self.positions, f"{self.method}; {a.method}",
                      a.area_m2, a.error_m2)


def region_grid(robot: Robot, engine, cons: Constraints, yaw_planar: bool,
                cells: int = 192, band_cells: int = 12, budget: int = 9216) -> RegionGrid:
    """The grid of :func:`application_region` (same arguments) and its constraint mask,
    without the union of the cells."""
    fixed = {0: 0.0} if yaw_planar else {}
    n_b, u = cons.wall_normal_body, cons.tool_axis_ee
    # np.allclose(u, WALL_NORMAL, atol=1e-12)'s test, without its set-up
    in_plane = abs(n_b[1]) < 1e-12 and bool(np.all(
        np.abs(u - WALL_NORMAL) <= 1e-12 + 1e-5 * np.abs(WALL_NORMAL)))
    sheets = band_grid(robot, fixed, cons.orientation_tolerance_rad, cells, band_cells,
                       math.atan2(n_b[2], n_b[0])) if in_plane else None
    if sheets is not None:
        method = "pitch band grid (last joint solved for the tool pitch)"
    elif robot.nq > GRID_MAX_JOINTS:
        grid = (f"a pitch band grid needs at most {BAND_MAX_DIMS - 1} free joints and a "
                f"joint-box grid over {robot.nq} joints is too coarse to resolve the region"
                if in_plane and pitch_parametrisation(robot, fixed) is not None else
                f"a joint-box grid over {robot.nq} joints is too coarse to resolve the region")
        return RegionGrid((), np.zeros((0, robot.nq)), np.zeros((0, 3)),
                          f"sampled configurations only ({grid})")
    else:
        n = max(2, int(budget ** (1.0 / robot.nq)))
        axes = [np.linspace(robot.q_lower[i], robot.q_upper[i], n + 1) for i in range(robot.nq)]
        sheets = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)[None]
        method = "joint-box grid projected on X-Z"
    parts, Qs, Ps = [], [], []
    for G in sheets:
        Q = G.reshape(-1, robot.nq)
        res = engine.compute(Q, jacobian=False)
        ok = cons.mask(Q, res.p_ee_body, res.R_ee_body)
        P = res.p_ee_body.reshape(G.shape[:-1] + (3,))
        parts.append((P[..., [0, 2]], ok.reshape(G.shape[:-1])))
        Qs.append(Q[ok])
        Ps.append(res.p_ee_body[ok])

    def test_xz(Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        res = engine.compute(Q, jacobian=False)
        return res.p_ee_body[:, [0, 2]], cons.mask(Q, res.p_ee_body, res.R_ee_body)

    return RegionGrid(tuple(parts), np.vstack(Qs), np.vstack(Ps), method, tuple(sheets),
                      test_xz)
