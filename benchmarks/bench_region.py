"""Benchmark: the application region of an arm of three pitch joints, its 3-D pitch band
grid united through the cells' faces against each cell's convex hull, in one run.

Run by hand:  PYTHONPATH=src python benchmarks/bench_region.py [LINK_M]
The arm: a 2 kg body box, three pitch joints 0.2 m ahead of its centre and ``LINK_M``
(default 0.15) m apart, joint limits ±2 rad, the tool tip one link past the last joint;
the default design's task (borrowed, as for any bare URDF). Its regions (the contact
attitude and the level body) are 3-D grids: the two free joints and the tool's pitch
band, 193 x 193 x 13 corners a sheet. For each region the script times
:func:`amdesign.workspace.region_area.region_area` (the inner union, the outer bound,
CPU s, best of 3) with the faces union (cells.py's default above ``FACES_MIN_CELLS``
cells) and with every 3-D grid united hull by hull, checks that the two agree (area and
bound to 1e-6 relative) and prints the ratio. The reference is the hull union, what the
code did before the faces; a plain Pinocchio loop has no part in a polygon union.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import amdesign.workspace.cells as cells
from amdesign.robot import load_robot
from amdesign.workspace.application import application_space
from amdesign.workspace.region_area import region_area

BODY = ('<link name="body"><inertial><origin xyz="0 0 0"/><mass value="2.0"/>'
        '<inertia ixx="0.02" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>'
        '<collision><geometry><box size="0.3 0.3 0.08"/></geometry></collision></link>')


def three_pitch_urdf(link_m: float) -> str:
    """URDF text of the arm the module docstring describes."""
    links, joints, parent = [BODY], [], "body"
    for i in range(3):
        links.append(f'<link name="l{i}"><inertial><origin xyz="0.02 0 0"/>'
                     '<mass value="0.05"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" '
                     'ixy="0" ixz="0" iyz="0"/></inertial></link>')
        xyz = "0.2 0 0" if i == 0 else f"{link_m} 0 0"
        joints.append(f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
                      f'<child link="l{i}"/><origin xyz="{xyz}"/><axis xyz="0 1 0"/>'
                      '<limit lower="-2" upper="2" effort="3" velocity="3"/></joint>')
        parent = f"l{i}"
    links.append('<link name="tip"/>')
    joints.append(f'<joint name="tip_fixed" type="fixed"><parent link="{parent}"/>'
                  f'<child link="tip"/><origin xyz="{link_m} 0 0"/></joint>')
    return f'<robot name="three_pitch">{"".join(links)}{"".join(joints)}</robot>'


def best_cpu(grid, rounds: int = 3):
    """(region_area of ``grid``, best CPU seconds over ``rounds`` calls)."""
    best, out = np.inf, None
    for _ in range(rounds):
        t0 = time.process_time()
        out = region_area(grid)
        best = min(best, time.process_time() - t0)
    return out, best


def main() -> None:
    link_m = float(sys.argv[1]) if len(sys.argv) > 1 else 0.15
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "three_pitch.urdf"
        path.write_text(three_pitch_urdf(link_m))
        robot = load_robot(str(path), "tip")
    task = robot.design.task
    print(f"three pitch joints, links {link_m} m; task {task.force_N} N, "
          f"tolerance {task.orientation_tolerance_rad:.3f} rad")
    ok = True
    for attitude in ("contact", "level"):
        grid = application_space(robot, task, 2000, 0, attitude).grid
        shapes = [P2.shape[:-1] for P2, _ in grid.sheets]
        counts = [int(cells.cell_mask(valid).sum()) for _, valid in grid.sheets]
        faces, t_faces = best_cpu(grid)
        default = cells.FACES_MIN_CELLS
        cells.FACES_MIN_CELLS = np.iinfo(np.int64).max  # every grid hull by hull
        try:
            hulls, t_hulls = best_cpu(grid)
        finally:
            cells.FACES_MIN_CELLS = default
        d_area = abs(faces.area_m2 - hulls.area_m2) / hulls.area_m2
        d_bound = abs(faces.error_m2 - hulls.error_m2) / hulls.area_m2
        agree = d_area < 1e-6 and d_bound < 1e-6
        ok &= agree
        print(f"{attitude}: sheets {shapes}, cells in the region {counts}")
        print(f"  faces: {faces.area_m2 * 1e4:.4f} ± {faces.error_m2 * 1e4:.4f} cm², "
              f"{t_faces:.2f} s CPU")
        print(f"  hulls: {hulls.area_m2 * 1e4:.4f} ± {hulls.error_m2 * 1e4:.4f} cm², "
              f"{t_hulls:.2f} s CPU")
        print(f"  faces / hulls: {t_faces / t_hulls:.2f}x the CPU; area {d_area:.1e}, "
              f"bound {d_bound:.1e} apart (relative): {'agree' if agree else 'DIFFER'}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
