"""What would make a failing servo check pass (sizing/fixes.py, the verdict's fixes): each
break-even value is the boundary of its check, and the lightest passing servos pass."""

from __future__ import annotations

import helpers
import numpy as np
import pytest

from amdesign.assessment import NOT_FIX
from amdesign.assumptions import _break_even
from amdesign.robot import load_robot
from amdesign.sizing.fixes import BISECTIONS, CONTACT_PEAK, HELD, BreakEven, Fixes, JointFix
from amdesign.sizing.loads import make_load_case, torques
from amdesign.sizing.rating import ratings, rms_torque
from amdesign.sizing.selection import with_servos
from amdesign.verdict import FAIL, WARN
from amdesign.verdict.stages import _heat, servo_findings
from amdesign.verdict.summary import _break_even_text


@pytest.fixture(scope="module")
def a(default_robot):
    return helpers.assessment(default_robot, samples=3000)


def _peak_ok(a, joint: int, **changes) -> bool:
    task = a.task.replace(**changes)
    r = ratings(a.vehicle)
    req = np.max(torques(a.vehicle, a.application.configs,
                         make_load_case(a.vehicle, task)).total[:, joint])
    return bool(r.peak_Nm[joint] >= r.safety_factor * req)


def test_the_default_arm_fails_and_its_fixes_sit_on_the_boundary(a):
    fx = a.fixes
    assert fx.joints, "the paper's arm fails some check at the default task"
    step = a.task.friction_coefficient * 2.0 ** -BISECTIONS * 4
    for jf in fx.joints:
        if jf.check != "peak":
            continue
        i = a.vehicle.joint_names.index(jf.joint)
        be = {b.assumption: b for b in jf.break_even}
        mu = be["friction_coefficient"].value
        if mu is not None:
            assert _peak_ok(a, i, friction_coefficient=mu)
            assert not _peak_ok(a, i, friction_coefficient=mu + 1e-6 + step)
        F = be["force_N"].value
        if F is not None:
            assert _peak_ok(a, i, force_N=F)
            assert not _peak_ok(a, i, force_N=F * (1 + 1e-6) + 1e-9)
        sz = next(j for j in a.sizing.joints if j.name == jf.joint)
        assert be["safety_factor"].value == pytest.approx(sz.margin)


def test_the_heat_fix_is_the_longest_press(a):
    for jf in a.fixes.joints:
        if jf.check == "heat":
            h = next(x for x in a.sizing.heat if x.name == jf.joint)
            be = {b.assumption: b for b in jf.break_even}
            assert be["press_s"].value == pytest.approx(h.longest_press_s)
            duty = be["press_s"].value / a.task.cycle_s
            assert rms_torque(h.press_torque_Nm, h.rest_torque_Nm, duty) == pytest.approx(
                h.continuous_rating_Nm, rel=1e-9)


def test_the_capacity_is_the_smaller_of_the_two_checks(a):
    fx = a.fixes
    assert fx.capacity_N == min(fx.capacity_peak_N, fx.capacity_heat_N)
    assert fx.capacity_peak_N == pytest.approx(a.sizing.capacity.min_over_set_N)


def test_the_lightest_passing_servos_pass_every_check(a):
    sf = a.servo_fix
    assert sf.servos and sf.passes, sf
    v = a.verdict(("contact", "sizing"))
    assert not v.does_task and sf.servos[0] in v.headline
    blocked = {b.subject for b in v.blocking}
    assert {"joint3"} <= blocked
    for b in v.blocking:
        codes = [f.code for f in b.findings]
        assert len(codes) == len(set(codes)) and all(f.level == FAIL for f in b.findings)
        assert not ({"servo_margin", "servo_margin_contact"} <= set(codes))  # one per check
        assert all(f.fix for f in b.findings if f.code.startswith("servo_"))
    names = [x.name for x in v.assumptions]
    assert {"force", "friction", "servo ratings", "safety factor", "duty cycle"} <= set(names)
    assert any(x.estimate and "HS-77BB" in x.name for x in v.assumptions)


@pytest.mark.parametrize("changes", [{}, {"force_N": 9.0}, {"friction_coefficient": 0.9}])
def test_the_servo_fix_is_the_full_reassessment_of_the_built_design(default_robot, changes):
    # the fix's re-assessment skips the whole-workspace servo check and the cvxpy
    # cross-check: what it reports must be what a full assessment of the same build says
    a = helpers.assessment(default_robot, helpers.task_of(default_robot, **changes),
                           samples=3000)
    sf = a.servo_fix
    if not sf.servos:
        pytest.skip(f"no passing servos: {sf.message}")
    built = with_servos(a.vehicle, sf.servos)
    b = helpers.assessment(built, a.task, samples=3000)
    assert b.sizing.workspace_joints is not None and b.sizing.capacity.agree is not None
    again = b.findings(("workspace", "contact", "sizing", "statics"))
    assert sf.remaining_fails == [f.message for f in again if f.level == FAIL]
    assert sf.remaining_warnings == [f.message for f in again if f.level == WARN
                                     and f.code not in NOT_FIX]
    assert sf.arm_mass_kg == built.arm_mass_kg
    assert sf.cog_shift_max_m == b.workspace.summary.cog_shift_max_m
    assert sf.application_area_m2 == b.workspace.summary.application_space.area_m2


def test_a_fix_says_plainly_which_assumptions_no_value_makes_pass():
    """z1's heat check: no μ and no force down to 0 passes, and not even a 0 s press (its
    hold between touches alone is above the rating): said as such, not as 'passes at no μ
    ... passes' or 'presses of at most 0.00 s'; found values stay 'passes at ...'."""
    none = JointFix("joint2", "heat", [BreakEven("friction_coefficient", 0.5833333, None, ""),
                                       BreakEven("force_N", 8.5, None, "N"),
                                       BreakEven("press_s", 5.0, 0.0, "s")])
    # the F and μ values found keep the task's configurations: said once, where they are
    # shown (not where no value passes, nor at a given pose, where they are exact)
    held = f"; F and μ values {HELD}"
    assert _break_even_text(none) == (
        "no μ in [0, 0.583] passes; no force in [0, 8.5 N] passes; no press length passes "
        "(the hold between touches alone is too much)")
    some = JointFix("joint1", "heat", [BreakEven("friction_coefficient", 0.5833333, 0.339, ""),
                                       BreakEven("press_s", 5.0, 1.69, "s"),
                                       BreakEven("force_N", 8.5, None, "N")])
    assert _break_even_text(some) == ("passes at μ ≤ 0.339 (now 0.583), or presses of at "
                                      "most 1.69 s (now 5 s); no force in [0, 8.5 N] passes"
                                      + held)
    assert HELD not in _break_even_text(some, held=False)
    press = JointFix("joint1", "heat", [BreakEven("press_s", 5.0, 1.69, "s")])
    assert _break_even_text(press) == "passes at presses of at most 1.69 s (now 5 s)"


def test_a_heat_finding_whose_hold_alone_overheats_allows_no_press():
    """longest_press_s is 0 when resting alone overheats: the finding says no press length
    passes, not 'presses of up to 0.0 s'."""
    joint = {"name": "joint2", "servo": "S", "heat_margin": 0.4, "continuous_rating_Nm": 0.1,
             "rms_torque_Nm": 0.25, "continuous_source": "the rule × stall",
             "longest_press_s": 0.0}
    (f,) = _heat([joint], {"press_s": 5.0, "cycle_s": 30.0})
    assert f.level == FAIL and "allows presses" not in f.message
    assert f.message.endswith("no press length passes: the hold between touches alone is "
                              "above its continuous rating")
    (g,) = _heat([{**joint, "longest_press_s": 1.3}], {"press_s": 5.0, "cycle_s": 30.0})
    assert g.message.endswith("it allows presses of up to 1.3 s per cycle")
    # just short of the task's press: as many decimals as it takes to tell them apart
    # (helper-31: a FAIL said 'up to 5.0 s' for 4.97 s of a 5 s press)
    (h,) = _heat([{**joint, "heat_margin": 0.99, "longest_press_s": 4.97}],
                 {"press_s": 5.0, "cycle_s": 30.0})
    assert h.message.endswith("it allows presses of up to 4.97 s per cycle")


def test_a_joint_with_no_load_prints_what_it_needs():
    """'no load' covers a rounding zero (7.7e-19 N·m: printed 0) and a margin past 1e6 (a
    30 N·m servo needing 2e-5 N·m: printed as needed, not as under 1e-6)."""
    joint = {"name": "joint1", "servo": "S", "peak_rating_Nm": 30.0}
    (zero,) = servo_findings([{**joint, "torque_total_Nm": 7.7e-19, "margin": 3.9e19}],
                             "servo_margin", "over the set", 1.5, FAIL)
    assert zero.message.endswith("no load (required 0 N·m)")
    (tiny,) = servo_findings([{**joint, "torque_total_Nm": 2e-5, "margin": 1.5e6}],
                             "servo_margin", "over the set", 1.5, FAIL)
    assert tiny.message.endswith("no load (required 2e-05 N·m)")


def _contact_peak_ok(a, joint: int, **changes) -> bool:
    task = a.task.replace(**changes)
    r = ratings(a.vehicle)
    req = torques(a.vehicle, a.contact_config[None],
                  make_load_case(a.vehicle, task)).total[0, joint]
    return bool(r.peak_Nm[joint] >= r.safety_factor * req)


def test_a_contact_pose_fail_gets_the_contact_pose_fix(a):
    """A FAIL at the contact pose is fixed at the contact pose: its break-even safety
    factor is that pose's margin and its μ and F bound that pose's check (before: the
    application space's fix, 1.09 against the pose's 1.19 for joint1)."""
    contact = [jf for jf in a.fixes.joints if jf.check == CONTACT_PEAK]
    failing = [j for j in a.sizing.contact_joints if j.ok is False]
    assert {jf.joint for jf in contact} == {j.name for j in failing} and failing
    step = a.task.friction_coefficient * 2.0 ** -BISECTIONS * 4
    for jf in contact:
        i = a.vehicle.joint_names.index(jf.joint)
        be = {b.assumption: b for b in jf.break_even}
        pose = next(j for j in a.sizing.contact_joints if j.name == jf.joint)
        assert be["safety_factor"].value == pytest.approx(pose.margin)
        mu, F = be["friction_coefficient"].value, be["force_N"].value
        assert mu is not None and F is not None
        assert _contact_peak_ok(a, i, friction_coefficient=mu)
        assert not _contact_peak_ok(a, i, friction_coefficient=mu + 1e-6 + step)
        assert _contact_peak_ok(a, i, force_N=F)
        assert not _contact_peak_ok(a, i, force_N=F * (1 + 1e-6) + 1e-9)
    v = a.verdict(("contact", "servos", "statics"))
    for f in (f for b in v.blocking for f in b.findings if f.code == "servo_margin_contact"):
        pose = next(j for j in a.sizing.contact_joints if j.name == f.subject)
        assert f"safety factor ≤ {pose.margin:.3g} " in f.fix, f.fix


def test_servos_fitted_to_a_urdf_are_rated_by_their_catalogue(tmp_path, default_robot):
    """A bare URDF's servo fix is re-checked with the chosen servos' ratings, not the
    URDF's effort limits (before: the fix 'passed' in its table and failed its re-check)."""
    path = default_robot.urdf_file()
    urdf = load_robot(path, "ee", from_design=False)
    a = helpers.assessment(urdf, default_robot.design.task, samples=3000)
    sf = a.servo_fix
    assert sf.servos and sf.passes, sf.remaining_fails
    built = with_servos(urdf, sf.servos)
    r = ratings(built)
    catalogue = [default_robot.design.servo_named(s) for s in sf.servos]
    np.testing.assert_array_equal(r.peak_Nm, [s.peak_torque_Nm for s in catalogue])
    np.testing.assert_array_equal(r.continuous_Nm, [s.continuous_torque_Nm for s in catalogue])
    assert r.servo == tuple(sf.servos)
    np.testing.assert_array_equal(ratings(urdf).peak_Nm, urdf.effort_limit_Nm)


def test_no_press_length_reads_the_same_in_the_assumptions():
    """A heat break-even of 0 s (resting alone overheats) is 'none in range' in the
    assumptions, as the finding says 'no press length passes' (before: 'passes at 0 s')."""
    fx = Fixes([JointFix("joint3", "heat", [BreakEven("press_s", 5.0, 0.0, "s")])],
               None, None, None, None)
    line = _break_even(fx, "press_s", " s")
    assert line == "joint3 heat: no value in range passes", line
    fx = Fixes([JointFix("joint3", "heat", [BreakEven("press_s", 5.0, 1.5, "s")])],
               None, None, None, None)
    assert _break_even(fx, "press_s", " s") == "joint3 heat passes at 1.5 s"


def test_the_assumptions_give_the_break_evens_of_the_checks_made(a):
    """A verdict of the servos at the contact pose alone (statics, simulate) gives that
    pose's break-even values, not the application space's or the heat check's, which it
    does not make; the report's gives the set's and the heat's."""
    pose = a.verdict(("contact", "servos", "statics"))
    whole = a.verdict(("workspace", "contact", "sizing", "statics"))

    def line(v, name):
        return next(x.break_even for x in v.assumptions if x.name == name)

    by = {(jf.joint, jf.check): {b.assumption: b.value for b in jf.break_even}
          for jf in a.fixes.joints}
    sf_pose = line(pose, "safety factor")
    for (joint, check), be in by.items():
        text = f"{joint} {check} passes at {be.get('safety_factor', 0):.3g}"
        if check == CONTACT_PEAK:
            assert text in sf_pose, sf_pose
        elif check == "peak":
            assert f"{joint} peak passes" not in sf_pose and text in line(whole,
                                                                           "safety factor")
    assert "heat" not in line(pose, "force") and "heat" in line(whole, "force")
    assert CONTACT_PEAK not in line(whole, "safety factor")  # the set's values bind first


def test_force_and_friction_break_evens_say_what_they_keep(a):
    """A lower force or μ lowers the body's pitch and thrusts, which moves the application
    space and the contact pose; the break-even values keep the task's (a user who set
    6.5 N found joint1 still failing at the new pose): the assumptions say so where those
    values are shown, and only there (the safety factor's and the press's keep nothing)."""
    from amdesign.assumptions import assumptions

    rows = {x.name: x for x in assumptions(a.vehicle, a.task, fixes=a.fixes)}
    assert rows["force"].break_even.endswith(HELD)
    assert rows["friction"].break_even.endswith(HELD)
    for name in ("safety factor", "duty cycle"):
        assert HELD not in (rows[name].break_even or ""), name


def test_at_a_given_pose_the_force_values_are_exact_and_say_nothing_held(default_robot):
    """A given contact pose does not move with F and μ: its fixes carry no 'held' caveat,
    and the printed force makes the check pass exactly there (the review's case:
    --config 0,35,-15 deg, joint1 passes at the printed force)."""
    import math

    from amdesign.assumptions import assumptions

    q = (0.0, math.radians(35.0), math.radians(-15.0))
    a = helpers.assessment(default_robot, samples=2000, config_rad=q)
    assert a.sizing.mode == "config" and not a.fixes.held
    rows = {x.name: x for x in assumptions(a.vehicle, a.task, fixes=a.fixes)}
    assert HELD not in (rows["force"].break_even or "")
    jf = a.fixes.for_joint("joint1", "peak")
    value = next(b.value for b in jf.break_even if b.assumption == "force_N")
    at = helpers.assessment(default_robot, helpers.task_of(default_robot, force_N=value * 0.999),
                            samples=2000, config_rad=q)
    assert next(j for j in at.sizing.joints if j.name == "joint1").ok


def test_the_fix_s_warnings_leave_out_the_input_caveats(tmp_path):
    """A bare URDF's re-check carries the contact-model notes (the platform borrowed, its
    levers' L): caveats of the inputs, there with or without the fix, not warnings of the
    fix (review: '(no FAIL; 4 warnings)', two of them these notes)."""
    from test_prismatic_arm import arm_urdf  # its quad, every joint made revolute

    path = tmp_path / "quad.urdf"
    path.write_text(arm_urdf().replace('type="prismatic"', 'type="revolute"'))
    a = helpers.assessment(load_robot(path, "tool_tip"), samples=2000)
    notes = [f for f in a.findings() if f.code == "contact_model"]
    assert notes, "the bare URDF's findings carry the contact-model notes"
    sf = a.servo_fix
    assert sf.servos, sf.message
    assert not {f.message for f in notes} & set(sf.remaining_warnings)
    assert "planar model" not in sf.warning_subjects
