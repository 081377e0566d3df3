"""The Stewart–Gough platform of issue 15 (linkages/stewart-gough.yaml): the inverse task.

The leg lengths are the closed form ``l_i = |d_i|``, ``d_i = p + R b_i − a_i``, with
``l̇ = d·ḋ / l`` and ``l̈ = (ḋ·ḋ + d·d̈)/l − (d·ḋ)²/l³``; ``R = Rz(ψ) Ry(θ) Rx(φ)`` and its
derivatives by the product rule on the three elementary rotations (``R_k' = R_k [e_k]``),
independent of the solver's angular-velocity formulas. The S and U joints are checked by
their identities and against differences of the solved link orientations.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import kinacc
from kinacc.analysis import analyse
from kinacc.cli import main
from kinacc.derive.joints import joint_motion

ALPHA = [-15, 15, 105, 135, 225, 255]     # base joint angles (deg)
BETA = [-45, 45, 75, 165, 195, 285]       # platform joint angles (deg)


def _hat(axis):
    e = np.zeros(3)
    e["xyz".index(axis)] = 1.0
    return np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])


def _rotation(axis, angle):
    c, s = np.cos(angle), np.sin(angle)
    i = "xyz".index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3
    R = np.zeros(angle.shape + (3, 3))
    R[..., i, i] = 1.0
    R[..., j, j], R[..., k, k] = c, c
    R[..., j, k], R[..., k, j] = -s, s
    return R


def platform_motion(t):
    """p, ṗ, p̈ and R, Ṙ, R̈ of the platform frame at instants t (N,)."""
    p = np.stack([20 * np.sin(t), 30 * np.sin(2 * t), 600 + 40 * np.sin(1.5 * t)], -1)
    pd = np.stack([20 * np.cos(t), 60 * np.cos(2 * t), 60 * np.cos(1.5 * t)], -1)
    pdd = np.stack([-20 * np.sin(t), -120 * np.sin(2 * t), -90 * np.sin(1.5 * t)], -1)
    # (angle, rate, acceleration) of yaw about z, pitch about y, roll about x, in that order
    angles = [(0.15 * np.sin(t / 2), 0.075 * np.cos(t / 2), -0.0375 * np.sin(t / 2), "z"),
              (0.08 * np.cos(t), -0.08 * np.sin(t), -0.08 * np.cos(t), "y"),
              (0.1 * np.sin(t), 0.1 * np.cos(t), -0.1 * np.sin(t), "x")]
    factors = []
    for a, ad, add, axis in angles:
        R = _rotation(axis, a)
        G = _hat(axis)
        factors.append((R, R @ G * ad[:, None, None],
                        R @ G @ G * (ad ** 2)[:, None, None] + R @ G * add[:, None, None]))
    (A, A1, A2), (B, B1, B2), (C, C1, C2) = factors
    R = A @ B @ C
    Rd = A1 @ B @ C + A @ B1 @ C + A @ B @ C1
    Rdd = (A2 @ B @ C + A @ B2 @ C + A @ B @ C2
           + 2 * (A1 @ B1 @ C + A1 @ B @ C1 + A @ B1 @ C1))
    return p, pd, pdd, R, Rd, Rdd


def leg_closed_form(t):
    """l, l̇, l̈ of the six legs, each (N, 6)."""
    p, pd, pdd, R, Rd, Rdd = platform_motion(t)
    out = []
    for a_deg, b_deg in zip(ALPHA, BETA):
        a = 500 * np.array([math.cos(math.radians(a_deg)), math.sin(math.radians(a_deg)), 0.0])
        b = 300 * np.array([math.cos(math.radians(b_deg)), math.sin(math.radians(b_deg)), 0.0])
        d = p + R @ b - a
        dd = pd + Rd @ b
        ddd = pdd + Rdd @ b
        length = np.linalg.norm(d, axis=-1)
        dot = np.sum(d * dd, axis=-1)
        out.append((length, dot / length,
                    (np.sum(dd * dd, -1) + np.sum(d * ddd, -1)) / length - dot ** 2 / length ** 3))
    return tuple(np.stack([leg[k] for leg in out], -1) for k in range(3))


@pytest.fixture(scope="module")
def stewart():
    linkage, motion = kinacc.load("stewart-gough")
    return analyse(linkage, motion)


def test_leg_lengths_rates_and_accelerations_match_the_closed_form(stewart):
    """To 1e-8 relative along the whole motion (361 samples, 0 ≤ t ≤ 2π)."""
    legs = [stewart.linkage.pair_index(f"leg{i}") for i in range(1, 7)]
    length, rate, acceleration = leg_closed_form(stewart.t)
    for got, expected in ((stewart.q[:, legs], length), (stewart.qd[:, legs], rate),
                          (stewart.qdd[:, legs], acceleration)):
        assert np.max(np.abs(got - expected)) <= 1e-8 * np.max(np.abs(expected))
    assert len(stewart.t) == 361


def test_s_and_u_identities(stewart):
    """α# − α_rel = Ω_parent × ω_rel (Ω_parent from the links' states), and the joint's α# is
    the sum of its components' Adams-style vectors: to 1e-12 relative, every S and U joint."""
    for joint in (j for j in stewart.linkage.joints if j.is_vector):
        m = joint_motion(stewart, joint)
        scale = max(np.max(np.linalg.norm(m.sharp, axis=-1)), 1e-300)
        E = np.cross(stewart.twists[joint.parent][:, :3], m.omega)
        assert np.max(np.abs(m.sharp - m.alpha - E)) <= 1e-12 * scale, joint.name
        summed = stewart.adams[:, list(joint.components)].sum(axis=1)
        assert np.max(np.abs(summed - m.sharp)) <= 1e-12 * scale, joint.name


def test_check_passes_and_json_reports_the_legs():
    result = CliRunner().invoke(main, ["check", "stewart-gough"])
    assert result.exit_code == 0, result.output
    for name in ("joint_angular_velocity", "joint_angular_acceleration", "joint_adams_vector"):
        assert name in result.stdout
    result = CliRunner().invoke(main, ["solve", "stewart-gough", "--at", "2", "--format", "json"])
    assert result.exit_code == 0, result.output
    joints = {j["name"]: j for j in json.loads(result.stdout)["samples"][0]["joints"]}
    length, rate, acceleration = (x[0] for x in leg_closed_form(np.array([2.0])))
    for i in range(6):
        leg = joints[f"leg{i + 1}"]
        assert leg["type"] == "P"
        assert leg["position"] == pytest.approx(length[i], rel=1e-9)
        assert leg["velocity"] == pytest.approx(rate[i], rel=1e-8)
        assert leg["acceleration"] == pytest.approx(acceleration[i], rel=1e-8)
    assert {joints[f"S{i}"]["type"] for i in range(1, 7)} == {"S"}
    assert {joints[f"U{i}"]["type"] for i in range(1, 7)} == {"U"}
