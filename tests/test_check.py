"""``kinacc check``: it passes on every shipped linkage, and each check catches what it is for.

The failing cases inject a wrong result through monkeypatch at the solver's seams (what a bug
there would produce) or use a file whose motion cannot be followed; each must fail with the
check that names the fault, and only that one where the fault is specific.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc
import kinacc.analysis as analysis
from kinacc.cli import main
from kinacc.geometry.transform import rotation_about_axis
from kinacc.input.catalog import linkage_dir
from kinacc.verify.check import (
    DEFAULT_SAMPLES,
    STEP_FRACTION,
    _vee,
    first_derivative,
    second_derivative,
    verify,
)
from tests.conftest import SCARA_HEAD, write

SHIPPED = sorted(linkage_dir().glob("*.yaml"))
NAMES = ["residual", "velocity", "acceleration", "link_angular_velocity", "adams_vector",
         "perpendicular", "axial", "fixed_link"]
#: The checks of S and U joints whole (linkages with joints of several freedoms).
JOINT_NAMES = ["joint_angular_velocity", "joint_angular_acceleration", "joint_adams_vector"]


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_check_passes_on_every_shipped_linkage(path):
    result = CliRunner().invoke(main, ["check", str(path), "--format", "json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["passed"] is True
    linkage, _ = kinacc.load(str(path))
    names = NAMES if not linkage.joints else NAMES[:5] + JOINT_NAMES + NAMES[5:]
    assert [c["name"] for c in doc["checks"]] == names
    by_name = {c["name"]: c for c in doc["checks"]}
    # A pass must mean something: the finite-difference tolerances are tight enough to catch
    # a relative error of 1e-4 in the rates and 1e-2 in the Adams-style vectors (a missing
    # term of the Lie screw or of E is an error of order 1). The bounds include rounding
    # terms that grow as ε/h (rates) and ε/h² (the Adams-style route's second differences of
    # rotation matrices): for the fast six-bar they reach 5.6e-5 and 1.1e-3, although the
    # errors measured there are below 1e-7 (kinacc/check.py's bounds are pessimistic there).
    for name in ("velocity", "acceleration", "link_angular_velocity"):
        # the rates' rounding bound grows with cond(J): the Stewart–Gough platform's 36
        # unknowns have cond ≈ 1e3, so its acceleration tolerance is 4.6e-4 (error 3e-9)
        limit = 1e-3 if path.stem == "stewart-gough" and name == "acceleration" else 1e-4
        assert by_name[name]["tolerance"] < limit, by_name[name]
    assert by_name["adams_vector"]["tolerance"] < 1e-2
    steps = doc["steps"]
    assert steps["h"] == pytest.approx(STEP_FRACTION * steps["time_scale"], rel=1e-12)
    assert steps["centers"] == min(DEFAULT_SAMPLES, steps["grid"])


def test_check_table_states_steps_and_tolerances():
    result = CliRunner().invoke(main, ["check", "four-bar", "--samples", "12"])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "time scale τ = " in out and "step h = 0.01 τ = " in out
    assert "stencil t + {-2h, -h, 0, +h, +2h}, Richardson-extrapolated" in out
    assert "tolerance = 10 × (truncation" in out
    for name in NAMES:
        assert name in out
    assert "relative to max |q̇| = " in out
    assert out.rstrip().endswith("all 8 checks pass")


# --------------------------------------------------------------------------- failures
def _failed(linkage, motion, **kwargs):
    verification = verify(linkage, motion, samples=15, **kwargs)
    return {c.name: c for c in verification.failed}


def test_missing_ground_derivative_term_fails_only_the_rotation_route(four_bar, monkeypatch):
    """α# computed as α s (the E term forgotten): the identities still hold, so only the
    independent route through rotation matrices can see it."""
    monkeypatch.setattr(analysis, "adams_style", lambda qdd, qd, axis, omega_parent, *rate:
                        np.asarray(qdd)[..., None] * axis)
    failed = _failed(*four_bar)
    assert set(failed) == {"adams_vector"}
    # E is a large part of α# on the moving pairs: an error of order 1, not a rounding one
    assert failed["adams_vector"].error > 0.1
    assert failed["adams_vector"].where in ("1-2", "2-3")


def _perturb(monkeypatch, change):
    real = analysis.rates

    def perturbed(*args, **kwargs):
        return change(real(*args, **kwargs))

    monkeypatch.setattr(analysis, "rates", perturbed)


def test_perturbed_accelerations_fail_acceleration_and_axial(fanuc, monkeypatch):
    def change(result):
        qdd = result.qdd.copy()
        qdd[:, 2] *= 1 + 1e-5
        return dataclasses.replace(result, qdd=qdd)

    _perturb(monkeypatch, change)
    failed = _failed(*fanuc)
    # E is derived as α# − α s (Result.difference), so a wrong α tilts E off ⟂ s as well
    assert set(failed) == {"acceleration", "axial", "perpendicular"}
    assert {failed[name].where for name in failed} == {"2-3"}


def test_perturbed_velocities_fail_velocity(four_bar, monkeypatch):
    def change(result):
        qd = result.qd.copy()
        qd[:, 1] += 1e-5 * np.max(np.abs(qd))
        return dataclasses.replace(result, qd=qd)

    _perturb(monkeypatch, change)
    failed = _failed(*four_bar)
    # the links' velocity states are derived from the pair rates (Result.twists): a wrong rate
    # moves the links it drives as well
    assert set(failed) == {"velocity", "link_angular_velocity"}
    assert failed["velocity"].where == "1-2"
    assert failed["velocity"].error == pytest.approx(1e-5, rel=1e-2)


def test_wrong_link_angular_velocity_fails(fanuc, monkeypatch):
    real = analysis.link_states

    def perturbed(*args):
        twists, accelerations = real(*args)
        twists = dict(twists)
        twists["4"] = twists["4"] + np.array([0, 0, 1e-4, 0, 0, 0])
        return twists, accelerations

    monkeypatch.setattr(analysis, "link_states", perturbed)
    failed = _failed(*fanuc)
    assert set(failed) == {"link_angular_velocity"}
    assert failed["link_angular_velocity"].where == "link 4"


def test_unconverged_positions_fail_the_residual(fanuc, monkeypatch):
    """A solver that hands back configurations 1e-8 rad off the solution."""
    real = analysis.rates

    def off(problem, motion, t, Q, tol=analysis.DEFAULT):
        Q = np.array(Q)
        Q[:, 3] += 1e-8
        return real(problem, motion, t, Q, tol)

    monkeypatch.setattr(analysis, "rates", off)
    failed = _failed(*fanuc)
    assert "residual" in failed
    assert 1e-9 < failed["residual"].error < 1e-7


def test_perturbed_result_fails_through_the_cli(monkeypatch):
    monkeypatch.setattr(analysis, "adams_style", lambda qdd, qd, axis, omega_parent, *rate:
                        np.asarray(qdd)[..., None] * axis)
    result = CliRunner().invoke(main, ["check", "fanuc", "--samples", "10"])
    assert result.exit_code == 1
    assert result.stderr == "kinacc: check failed: adams_vector\n"
    row = next(line for line in result.stdout.splitlines() if line.startswith("│ adams_vector"))
    assert "FAIL" in row
    assert "1 of 8 checks fail: adams_vector" in result.stdout


UNREACHABLE = "\nname: SCARA tilted\n" + SCARA_HEAD + """motion:
  time: {start: 0, stop: 2, intervals: 50}
  end_effector:
    position: [400 + 50*cos(t), 100 + 50*sin(t), 300 - 20*t]
    orientation: {rpy: [170 deg, 0, 30*t deg]}   # tilted 10°: a SCARA only turns about z
  branch:
    near: [0, 60, 0, 100]
"""


def test_unreachable_orientation_fails_the_analysis_check(tmp_path):
    path = write(tmp_path, UNREACHABLE)
    result = CliRunner().invoke(main, ["check", path])
    assert result.exit_code == 1
    assert result.stderr == "kinacc: check failed: analysis\n"
    out = " ".join(result.stdout.split())
    assert "analysis: position analysis along the grid: cannot assemble the linkage" in out
    assert "1 of 1 checks fail: analysis" in out
    doc = json.loads(CliRunner().invoke(main, ["check", path, "--format", "json"]).stdout)
    (check,) = doc["checks"]
    assert check["passed"] is False and check["t"] == 0.0 and check["error"] is None


def test_bad_file_is_an_input_error(tmp_path):
    result = CliRunner().invoke(main, ["check", str(tmp_path / "missing.yaml")])
    assert result.exit_code == 2
    assert result.stderr.startswith("kinacc: error: ") and "no such file" in result.stderr


# --------------------------------------------------------------------------- the routes
@pytest.mark.parametrize("h", [0.1, 0.05])
def test_richardson_remainders_are_the_stated_ones(h):
    """f' ≈ (4 D₁(h) − D₁(2h))/3 − h⁴ f⁽⁵⁾/30 and f'' likewise with −h⁴ f⁽⁶⁾/90 (the
    remainders the tolerances are built on): for sin at c = 0.3 the measured error divided by
    the stated remainder is 1 to O(h²) (the next term; at these steps rounding, ~eps/h², is
    1e-9 of the remainder)."""
    c = np.array([0.3])
    t = c[:, None] + h * np.array([-2, -1, 0, 1, 2.0])[None, :]
    d1_error = first_derivative(np.sin(t), h) - np.cos(c)
    d2_error = second_derivative(np.sin(t), h) + np.sin(c)
    assert d1_error / (-h**4 * np.cos(c) / 30) == pytest.approx(1, abs=2 * h**2)
    assert d2_error / (-h**4 * -np.sin(c) / 90) == pytest.approx(1, abs=2 * h**2)
    # exact for polynomials of degree 4 (first) and 5 (second derivative), up to rounding
    assert first_derivative(t**4, h) == pytest.approx(4 * c**3, rel=1e-12)
    assert second_derivative(t**5, h) == pytest.approx(20 * c**3, rel=1e-12)


def test_angular_velocity_and_acceleration_from_rotation_matrices():
    """Ω = vee(Ṙ Rᵀ) and α = vee(skew(R̈ Rᵀ)) for R = Rz(t) Rx(2t): Ω = z + 2 Rz(t) x and
    α = 2 z × Rz(t) x (the derivative of the rotating second axis)."""
    z, x = np.array([0, 0, 1.0]), np.array([1.0, 0, 0])
    h, c = 1e-3, 0.7
    ts = c + h * np.array([-2, -1, 0, 1, 2.0])
    R = np.stack([rotation_about_axis(z, t) @ rotation_about_axis(x, 2 * t) for t in ts])[None]
    Rt = R[0, 2].T
    omega = _vee(first_derivative(R, h) @ Rt)[0]
    alpha = _vee(second_derivative(R, h) @ Rt)[0]
    x_rot = rotation_about_axis(z, c) @ x
    np.testing.assert_allclose(omega, z + 2 * x_rot, atol=1e-10)
    np.testing.assert_allclose(alpha, 2 * np.cross(z, x_rot), atol=1e-8)


def test_time_scale_bounds_the_step(four_bar):
    """τ is the least of the duration, S_v/S_a and 1/max angular rate (module docstring)."""
    from kinacc.verify.check import time_scale

    linkage, motion = four_bar
    result = analysis.analyse(linkage, motion)
    tau = time_scale(result, np.ones(4))
    S_v, S_a = np.max(np.abs(result.qd)), np.max(np.abs(result.qdd))
    S_w = max(S_v, max(np.max(np.linalg.norm(V[:, :3], axis=-1)) for V in result.twists.values()))
    assert tau == pytest.approx(min(1.0, S_v / S_a, 1 / S_w), rel=1e-12)
    assert math.isclose(tau, 1 / S_w)  # the input turns at 2π rad/s; the coupler faster


def test_vanishing_quantities_are_measured_against_rounding(tmp_path):
    """Constant rates on parallel axes: q̈ = 0 and α# = 0 exactly, so the finite differences
    see only rounding; dividing by a vanishing maximum must not turn it into a failure."""
    from tests.test_identities import SCARA

    path = write(tmp_path, SCARA % """inputs:
    1-2: 30*t
    2-3: 40
    3-4: 0
    0-1: 0""")
    result = CliRunner().invoke(main, ["check", path, "--samples", "10", "--format", "json"])
    assert result.exit_code == 0, result.output
    by_name = {c["name"]: c for c in json.loads(result.stdout)["checks"]}
    for name in ("acceleration", "adams_vector"):
        assert "below the rounding bound" in by_name[name]["relative_to"]
    assert by_name["velocity"]["tolerance"] < 1e-5  # the rates do not vanish: a real check
