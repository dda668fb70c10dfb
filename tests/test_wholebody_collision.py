"""Contact of the whole vehicle with the wall (issue 25, item 1): every URDF body and rotor
disc, their support distances, the stop at the wall and the named collision."""

from __future__ import annotations

import math

import helpers
import numpy as np
import pinocchio as pin
import pytest

from amdesign.fullsystem.integrate import rk4_step_array
from amdesign.fullsystem.wholebody.collision import (
    CollisionBody,
    WallCollisions,
    collision_bodies,
)
from amdesign.fullsystem.wholebody.contact import Wall
from amdesign.fullsystem.wholebody.freeflyer import whole_body
from amdesign.fullsystem.wholebody.plant import Plant3D
from amdesign.fullsystem.wholebody.rotors import robot_rotors


def test_the_default_design_has_its_frame_rotor_discs_and_links_but_not_the_tool(robot):
    wb = whole_body(robot)
    bodies = collision_bodies(robot, wb, robot_rotors(robot), 0.1651)
    names = [b.name for b in bodies]
    assert [n for n in names if n.startswith("rotor")] == [
        f"rotor {i} disc (body_{i})" for i in (1, 2, 3, 4)]
    assert "body_0" in names and "link1_0" in names and "link2_0" in names
    assert not any(n.startswith("link3") for n in names)  # rigid with the tool: compliant
    with_tool = collision_bodies(robot, wb, robot_rotors(robot), 0.1651, include_tool=True)
    assert len(with_tool) == len(bodies) + 2


def test_a_urdf_without_rotor_geometry_gets_discs_from_its_rotor_layout(borinot):
    bodies = collision_bodies(borinot, whole_body(borinot), robot_rotors(borinot), 0.1)
    discs = [b for b in bodies if b.name.endswith("(rotor layout)")]
    assert len(discs) == 6 and all(b.kind == "cylinder" and b.size[0] == 0.1 for b in discs)


@pytest.mark.parametrize("kind,size", [("box", (0.12, 0.05, 0.03)),
                                       ("cylinder", (0.165, 0.005)),
                                       ("capsule", (0.02, 0.1)), ("sphere", (0.04,))])
def test_support_and_deepest_point_match_the_shape_sampled(kind, size):
    """The support of each primitive along a seeded random direction, and its deepest
    point, equal the extremes of points sampled densely on its surface (to the sampling's
    resolution); the deepest point is on the body (its height is the support)."""
    rng = np.random.default_rng(7)
    body = CollisionBody("b", "l", 1, pin.SE3.Identity(), kind, size)
    u = rng.normal(size=(200_000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    if kind == "box":
        pts = np.clip(u * 10.0, -1.0, 1.0) * np.asarray(size)
    elif kind == "cylinder":
        r, h = size
        a = rng.uniform(0, 2 * np.pi, 200_000)
        pts = np.column_stack([r * np.cos(a), r * np.sin(a), rng.choice([-h, h], a.size)])
    elif kind == "capsule":
        r, h = size
        pts = r * u + np.column_stack([0 * u[:, 0], 0 * u[:, 0],
                                       np.where(u[:, 2] > 0, h, -h)])
    else:
        pts = size[0] * u
    for n, R, c in _placements(rng, 5):
        ext, p = body.deepest(R, c, n)
        world = pts @ R.T + c
        assert ext == pytest.approx(float(np.max((world - c) @ n)), abs=2e-3 * max(size))
        assert body.support(R.T @ n) == pytest.approx(ext, abs=1e-12)
        assert float((p - c) @ n) == pytest.approx(ext, abs=1e-12)
        # the same point found in the body's own frame (the contact loop's path)
        assert np.allclose(c + R @ body.deepest_local(R.T @ n), p, atol=1e-12)


def _fly_into_the_wall(robot, h: float):
    """No rotors, no gravity, the arm servo-held: the vehicle at 0.5 m/s towards a wall its
    front rotor rims are 1 cm from (the tool 10 cm past the wall plane, off the model),
    0.8 s at the step ``h``: (bodies that touched, deepest depth m, final x speed m/s,
    clearance m, energy residual J, dissipated by collisions J, initial kinetic J)."""
    wb = whole_body(robot, gravity=False)
    rotors = robot_rotors(robot)
    q_c = np.array([0.0, 0.2345, 0.0711])
    q0 = wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], q_c)
    pin.framesForwardKinematics(wb.model, wb.data, q0)
    tip_x = float(wb.data.oMf[wb.ee_frame_id].translation[0])
    wall_x = float(np.max(rotors.positions_m[:, 0])) + 0.1651 + 0.01
    assert tip_x > wall_x + 0.05
    wall = Wall(point_m=np.array([wall_x, 0.0, 0.0]), normal=np.array([1.0, 0.0, 0.0]),
                stiffness_N_per_m=50.0, preload_N=2.0, damping_N_s_per_m=1.0,
                travel_m=0.15, friction_coefficient=0.0)
    plant = Plant3D(wb, rotors, np.full(3, 3.0), q_c, None, collisions=WallCollisions(
        wb, collision_bodies(robot, wb, rotors, 0.1651), wall, q0))
    v0 = np.zeros(wb.nv)
    v0[0] = 0.5
    y = plant.state(q0, v0, np.zeros(4))
    E0 = plant.stored_energy(y)
    touched, deepest = set(), 0.0
    for _ in range(int(round(0.8 / h))):
        plant.rhs(y, True)
        for i, depth, _, _, _ in plant.last["collisions"]:
            touched.add(plant.collisions.bodies[i].name)
            deepest = max(deepest, depth)
        y = rk4_step_array(plant.rhs, y, h)
        y[3:7] /= np.linalg.norm(y[3:7])
    E1, flows = plant.stored_energy(y), plant.energy_flows(y)
    lost = flows["dissipated_by_collisions_J"]
    residual = sum(E1.values()) - sum(E0.values()) - flows["supplied_by_servos_J"] + lost
    return (touched, deepest, float(plant.split(y)[1][0]), plant.collisions.clearance_m(
        wb.data), residual, lost, E0["kinetic_J"])


def test_a_vehicle_flown_into_the_wall_is_stopped_and_balances_its_energy(robot):
    """The vehicle flown into the wall is stopped there — its deepest body goes at most a
    few mm in (≈ v / ω_c = 2.5 mm) and comes back out —, the bodies that touched are the
    front rotor discs, and the energy it lost is what the collisions' dampers took: the
    residual is 4.6e-4 J of 0.34 J at the runs' 2 ms step and falls ~12× per halved step
    (3.7e-5 J at 1 ms), the integrator's error."""
    touched, deepest, vx, clearance, residual, lost, E0 = _fly_into_the_wall(robot, 0.002)
    assert touched and touched <= {"rotor 1 disc (body_1)", "rotor 4 disc (body_4)"}
    assert 1e-4 < deepest < 0.004
    assert clearance > -1e-3 and vx < 0.1  # stopped (and pushed back)
    assert lost > 0.05 * E0
    assert abs(residual) < 2e-3 * E0
    finer = _fly_into_the_wall(robot, 0.001)[4]
    assert abs(finer) < abs(residual) / 5.0


def test_a_touchdown_that_lets_the_rotors_reach_the_wall_is_a_named_collision(robot):
    """The strong-servo design's case B: the tool's 0.15 m travel is longer than the rotors'
    5 cm clearance, so when the spring gives way the front rotor discs reach the wall: the
    run names them, with the instant, and 'collision' with its sentence."""
    from amdesign.fullsystem.cases import CASE_B
    from amdesign.fullsystem.causes import sentence
    from amdesign.fullsystem.wholebody.touchdown import run_touchdown
    from amdesign.sizing.selection import with_servos

    strong = with_servos(robot, ["Dynamixel XM540-W270", "Dynamixel XM540-W270",
                                 "Dynamixel MX-64AT"])
    res = run_touchdown(strong, CASE_B, duration_s=1.2, q_contact=helpers.q_contact(strong),
                        task=strong.design.task)
    assert "collision" in res.causes and "collision" in res.run_causes
    names = {c["body"] for c in res.collisions}
    assert names and names <= {"rotor 1 disc (body_1)", "rotor 4 disc (body_4)"}
    first = min(c["time_s"] for c in res.collisions)
    assert res.cause_details["collision"]["time_s"] == first and 0.5 < first < 1.2
    assert res.min_body_clearance_m < 0.0 and all(c["max_depth_m"] < 0.005
                                                   for c in res.collisions)
    text = sentence("collision", res.cause_details["collision"])
    assert "rotor" in text and "s)" in text and not math.isnan(first)


def _placements(rng, count: int):
    """``count`` seeded (unit wall normal, body rotation, body centre) triples."""
    for _ in range(count):
        n = rng.normal(size=3)
        yield n / np.linalg.norm(n), pin.rpy.rpyToMatrix(*rng.uniform(-1, 1, 3)), \
            rng.normal(size=3)


def test_a_mesh_body_s_deepest_point_is_the_same_in_its_own_frame():
    rng = np.random.default_rng(11)
    pts = rng.normal(size=(30, 3)) * [0.1, 0.05, 0.02]
    body = CollisionBody("m", "l", 1, pin.SE3.Identity(), "points", (), points=pts)
    for n, R, c in _placements(rng, 5):
        ext, p = body.deepest(R, c, n)
        local = body.deepest_local(R.T @ n)
        assert any(np.allclose(local, v) for v in pts)  # a vertex of the hull
        assert np.allclose(c + R @ local, p, atol=1e-12)
        assert float(local @ (R.T @ n)) == pytest.approx(ext, abs=1e-12)


def test_clearance_and_energy_are_each_body_s_support_in_the_world(robot):
    """The clearance and the collisions' spring energy (one pass over the bodies, per kind
    of body as arrays) equal each body's depth computed on its own in the world: its
    frame's height above the wall plus its support along the normal (seeded poses with
    bodies of every kind on the root and the arm's joints, some in the wall)."""
    rng = np.random.default_rng(3)
    wb = whole_body(robot)
    shapes = [("box", (0.05, 0.02, 0.01), None), ("cylinder", (0.1, 0.005), None),
              ("capsule", (0.02, 0.06), None), ("sphere", (0.03,), None),
              ("points", (), rng.normal(size=(12, 3)) * [0.04, 0.02, 0.01])]
    bodies = []
    for joint in range(1, wb.model.njoints):
        for kind, size, pts in shapes:
            placement = pin.SE3(pin.rpy.rpyToMatrix(*rng.uniform(-1, 1, 3)),
                                rng.normal(size=3) * 0.05)
            bodies.append(CollisionBody(f"{kind}{joint}", "l", joint, placement, kind, size,
                                        points=pts))
    q0 = wb.configuration(np.zeros(3), [0.0, 0.0, 0.0, 1.0], np.zeros(wb.n_arm))
    n = np.array([1.0, 0.0, 0.0])
    in_wall = 0
    for wall_x in (0.05, 0.15, 0.3, 2.0):
        wall = Wall(point_m=np.array([wall_x, 0.0, 0.0]), normal=n, stiffness_N_per_m=50.0,
                    preload_N=2.0, damping_N_s_per_m=1.0, travel_m=0.15,
                    friction_coefficient=0.5)
        coll = WallCollisions(wb, bodies, wall, q0)
        for _ in range(3):
            q = wb.configuration(rng.normal(size=3) * 0.05, [0.0, 0.0, 0.0, 1.0],
                                 rng.uniform(-1.0, 1.0, wb.n_arm))
            pin.forwardKinematics(wb.model, wb.data, q)
            depths = []
            for b in coll.bodies:
                oM = wb.data.oMi[b.joint] * b.placement
                depths.append(float((oM.translation - wall.point_m) @ n)
                              + b.support(oM.rotation.T @ n))
            energy = sum(0.5 * b.stiffness_N_per_m * d * d
                         for b, d in zip(coll.bodies, depths, strict=True) if d > 0.0)
            clearance, got = coll.clearance_and_energy(wb.data)
            assert clearance == pytest.approx(-max(depths), abs=1e-12)
            assert got == pytest.approx(energy, rel=1e-12, abs=1e-15)
            in_wall += energy > 0.0
        assert wall_x < 2.0 or clearance > 0.0  # far: nothing in the wall
    assert in_wall >= 3  # bodies of the poses near the wall are in it
