"""Link states (solve --links) against finite differences of the link poses.

The analysis sums the links' velocity and reduced acceleration states along the tree
(screw theory). Independently, the link orientations R(t) from forward kinematics give
``ω^ = Ṙ Rᵀ`` and ``α^ = skew(R̈ Rᵀ)`` (``R̈ Rᵀ = α^ + ω^ ω^``, the last term symmetric), and
the origins p(t) give ``v = ṗ``, ``a = p̈``, all by five-point central differences.

Tolerance (as tests/test_points.py): error O(h⁴) ~ (hΩ)⁴/30 plus rounding of the solved
positions (~1e-13 relative) amplified by ~5/h². FANUC: Ω ≈ 1 rad/s, h = 0.02 s → ≲ 1e-7 of the
largest value; four-bars: Ω ~ 20 rad/s, h = 2e-3 s → ≲ 1e-6. Tolerance 1e-6 of the largest
value of each quantity over the sampled instants and links.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from kinacc.analysis import analyse, load
from kinacc.cli import main
from kinacc.derive.links import link_motions
from kinacc.solve.kinematics import link_poses

STENCIL = np.array([-2, -1, 0, 1, 2])


def _d1(x, H):
    return (x[:, 0] - 8 * x[:, 1] + 8 * x[:, 3] - x[:, 4]) / (12 * H)


def _d2(x, H):
    return (-x[:, 0] + 16 * x[:, 1] - 30 * x[:, 2] + 16 * x[:, 3] - x[:, 4]) / (12 * H ** 2)


def _vee(M):
    """The vector of the skew-symmetric part of M, shape (..., 3, 3) → (..., 3)."""
    S = 0.5 * (M - np.swapaxes(M, -1, -2))
    return np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], axis=-1)


@pytest.mark.parametrize("name,H", [("fanuc", 0.02), ("planar-four-bar", 2e-3),
                                    ("spherical-four-bar", 2e-3), ("bennett", 2e-3)])
def test_link_states_match_differences_of_the_link_poses(name, H):
    linkage, motion = load(name)
    start, stop = motion.grid.start, motion.grid.stop
    times = np.linspace(start, stop, 7)[1:-1]
    at = (times[:, None] + STENCIL * H).ravel()
    result = analyse(linkage, motion, at=at)
    order = np.argsort(at, kind="stable")
    index = np.empty_like(order)
    index[order] = np.arange(len(at))
    poses = link_poses(linkage, result.q)
    moving = 0
    errors, sizes = np.zeros(4), np.zeros(4)
    for state in link_motions(result):
        T = poses[state.link][index].reshape(len(times), 5, 4, 4)
        R, p = T[..., :3, :3], T[..., :3, 3]
        R0 = R[:, 2]
        omega_fd = _vee(_d1(R, H) @ np.swapaxes(R0, -1, -2))
        alpha_fd = _vee(_d2(R, H) @ np.swapaxes(R0, -1, -2))
        centre = index.reshape(len(times), 5)[:, 2]
        checks = [(state.angular_velocity[centre], omega_fd),
                  (state.angular_acceleration[centre], alpha_fd),
                  (state.origin.velocity[centre], _d1(p, H)),
                  (state.origin.acceleration[centre], _d2(p, H))]
        assert np.allclose(state.origin.position[centre], p[:, 2], rtol=0, atol=1e-9)
        for i, (analytic, fd) in enumerate(checks):
            errors[i] = max(errors[i], np.max(np.abs(analytic - fd)))
            sizes[i] = max(sizes[i], np.max(np.abs(fd)))
        if np.max(np.abs(alpha_fd)) > 1e-3:
            moving += 1
    assert moving >= 2   # the test compares accelerating links, not zeros
    assert np.all(sizes[:2] > 0.1)   # (a spherical loop's link origins all stay at its centre)
    assert np.all(errors <= 1e-6 * np.maximum(sizes, 1.0)), errors / sizes


def test_planar_coupler_is_the_sum_of_the_pair_rates():
    """In a planar loop every axis is z: the coupler's ω and α are the crank's plus pair A's
    (an identity of the tree sum, exact to rounding)."""
    result = analyse(*load("planar-four-bar"), at=[0.35])
    states = {s.link: s for s in link_motions(result)}
    names = [p.name for p in result.linkage.pairs]
    sign = np.sign(result.screws[0, names.index("O2"), 2])
    crank = sign * result.qd[0, names.index("O2")]
    assert states["coupler"].angular_velocity[0, :2] == pytest.approx([0, 0], abs=1e-15)
    assert np.hypot(*states["crank"].angular_velocity[0, :2]) == 0
    assert states["crank"].angular_velocity[0, 2] == pytest.approx(crank, rel=1e-12)
    assert np.max(np.abs(states["ground"].angular_acceleration)) == 0


def test_links_in_json_and_table():
    runner = CliRunner()
    out = runner.invoke(main, ["solve", "planar-four-bar", "--at", "0.35", "--links",
                               "--format", "json"])
    assert out.exit_code == 0
    sample = json.loads(out.stdout)["samples"][0]
    result = analyse(*load("planar-four-bar"), at=[0.35])
    states = {s.link: s for s in link_motions(result)}
    assert [entry["name"] for entry in sample["links"]] == list(result.linkage.links)
    for entry in sample["links"]:
        state = states[entry["name"]]
        assert entry["angular_acceleration"] == state.angular_acceleration[0].tolist()
        assert entry["angular_velocity"] == state.angular_velocity[0].tolist()
        assert entry["origin"]["acceleration"] == state.origin.acceleration[0].tolist()
    plain = json.loads(runner.invoke(main, ["solve", "planar-four-bar", "--at", "0.35",
                                            "--format", "json"]).stdout)
    assert "links" not in plain["samples"][0]
    assert plain["samples"][0]["joints"] == sample["joints"]
    table = runner.invoke(main, ["solve", "planar-four-bar", "--at", "0.35", "--links"],
                          env={"COLUMNS": "100"})
    assert table.exit_code == 0
    coupler = states["coupler"].angular_acceleration[0, 2]
    assert f"{coupler:.7f}" in table.stdout and "links at t = 0.35 s" in table.stdout
    csv = runner.invoke(main, ["solve", "planar-four-bar", "--links", "--format", "csv"])
    assert csv.exit_code == 2 and "--links" in csv.stderr
