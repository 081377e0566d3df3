"""Velocities and accelerations against finite differences of the solved positions, along the
whole motion of every shipped linkage.

Route: positions and velocities are solved exactly at t ± h and t ± h/2 (instants off the grid
are continued from the grid, not interpolated), and the central differences are Richardson-
extrapolated, ``D = (4 D(h/2) − D(h)) / 3``, whose truncation error is O(h⁴) · max|q⁽⁵⁾|.
With h = 1e-3 s that is below 5e-9 relative for every shipped linkage (the Watt six-bar's
output loop has the largest high derivatives: 7.5e-8 at h = 2e-3, 4.7e-9 at h = 1e-3, the h⁴
ratio); the noise is (position error ~1e-12) / h ≈ 1e-9. The tolerance, 1e-7 relative to the
largest value of the quantity over the motion, leaves a factor 20 for both.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinacc.analysis import analyse
from kinacc.input.catalog import linkage_dir
from kinacc.input.loader import load

H = 1e-3
#: The closed examples (besides the spherical four-bar fixture), by file stem.
CLOSED = ["planar-four-bar", "slider-crank", "six-bar", "bennett"]


def _richardson(f_plus_h, f_minus_h, f_plus_h2, f_minus_h2):
    d_h = (f_plus_h - f_minus_h) / (2 * H)
    d_h2 = (f_plus_h2 - f_minus_h2) / H
    return (4 * d_h2 - d_h) / 3


@pytest.mark.parametrize("which", ["fanuc", "puma", "four_bar"] + CLOSED)
def test_rates_match_finite_differences(request, which):
    if which in CLOSED:
        linkage, motion = load(str(linkage_dir() / f"{which}.yaml"))
    else:
        linkage, motion = request.getfixturevalue(which)
    grid = motion.grid.times()
    inner = grid[1:-1:3]  # every third interior grid instant keeps the suite fast
    offsets = np.array([0.0, H, -H, H / 2, -H / 2])
    at = (inner[:, None] + offsets[None, :]).ravel()
    result = analyse(linkage, motion, at=at)
    order = np.argsort(at, kind="stable")
    index = np.empty_like(order)
    index[order] = np.arange(len(at))  # analyse reports sorted instants
    q = result.q[index].reshape(len(inner), 5, -1)
    qd = result.qd[index].reshape(len(inner), 5, -1)
    qdd = result.qdd[index].reshape(len(inner), 5, -1)
    # unwrap angle differences (positions are defined modulo 2π)
    def delta(a, b):
        return np.vectorize(math.remainder)(a - b, 2 * math.pi)
    vel_fd = _richardson(delta(q[:, 1], q[:, 0]), delta(q[:, 2], q[:, 0]),
                         delta(q[:, 3], q[:, 0]), delta(q[:, 4], q[:, 0]))
    acc_fd = _richardson(qd[:, 1], qd[:, 2], qd[:, 3], qd[:, 4])
    vel_scale = np.max(np.abs(qd[:, 0]))
    acc_scale = np.max(np.abs(qdd[:, 0]))
    vel_err = np.max(np.abs(vel_fd - qd[:, 0])) / vel_scale
    acc_err = np.max(np.abs(acc_fd - qdd[:, 0])) / acc_scale
    print(f"{which}: worst relative FD error, velocity {vel_err:.2e}, acceleration {acc_err:.2e}")
    assert vel_err < 1e-7, vel_err
    assert acc_err < 1e-7, acc_err
    # the solved positions close the loops (or reach the pose) to Newton's stopping tolerance
    assert np.max(result.residual) < 1e-12
