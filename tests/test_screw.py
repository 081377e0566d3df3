"""Screw algebra against its definitions, on random stacks (seeded)."""

import numpy as np

from kinacc.geometry.screw import cross, lie_product, lie_screw


def test_lie_product_is_its_definition():
    """[(ω1 ; v1), (ω2 ; v2)] = (ω1 × ω2 ; ω1 × v2 − ω2 × v1), with numpy's cross; to rounding."""
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(2, 50, 6))
    expected = np.concatenate([np.cross(a[:, :3], b[:, :3]),
                               np.cross(a[:, :3], b[:, 3:]) - np.cross(b[:, :3], a[:, 3:])], axis=-1)
    np.testing.assert_allclose(lie_product(a, b), expected, rtol=0, atol=1e-14)
    np.testing.assert_allclose(cross(a[:, :3], b[:, :3]), np.cross(a[:, :3], b[:, :3]), atol=1e-15)


def test_lie_screw_is_the_double_sum():
    """L = Σ_{i<k} [r_i, r_k] summed pair by pair (theory.md), for chains of 1 … 7 screws and a
    stack of 40; the matrix route regroups the same products, so they agree to ~n² ε."""
    rng = np.random.default_rng(2)
    for n in range(1, 8):
        r = rng.normal(size=(40, n, 6))
        expected = np.zeros((40, 6))
        for k in range(n):
            for i in range(k):
                expected += lie_product(r[:, i], r[:, k])
        np.testing.assert_allclose(lie_screw(r), expected, rtol=0, atol=1e-13)


def test_lie_screw_of_parallel_revolutes_has_no_angular_part():
    """Planar chain (all axes ∥ z): ω_i × ω_k = 0, so L has no angular part — exactly."""
    rng = np.random.default_rng(3)
    r = np.zeros((10, 4, 6))
    r[..., 2] = rng.normal(size=(10, 4))
    r[..., 3:5] = rng.normal(size=(10, 4, 2))
    assert np.all(lie_screw(r)[:, :3] == 0.0)


def test_screws_from_the_structure_of_arrays_walk_are_the_matrix_walks():
    """kinematics.screws_at (poses as component arrays) against pair_screws of configuration's
    4 × 4 frames, at random configurations of every shipped linkage: serial arms, loops with
    reversed tree steps and chords, a prismatic pair. The same products in another order:
    1e-13 (of 1 and of the length scale) is ~100 ulps."""
    from kinacc.input.catalog import resolve
    from kinacc.input.loader import load
    from kinacc.solve.kinematics import configuration, pair_screws, screws_at

    rng = np.random.default_rng(4)
    for name in ("fanuc", "puma560", "planar-four-bar", "spherical-four-bar", "slider-crank",
                 "six-bar", "bennett"):
        linkage, _ = load(resolve(name))
        q = rng.uniform(-3, 3, size=(40, len(linkage.pairs)))
        expected = pair_screws(linkage, configuration(linkage, q)[1])
        scale = np.array([1.0] * 3 + [max(1.0, linkage.length_scale)] * 3)
        np.testing.assert_allclose(screws_at(linkage, q) / scale, expected / scale, rtol=0,
                                   atol=1e-13, err_msg=name)


def test_helical_screw_from_the_walk(tmp_path):
    """An H pair of pitch h: (s ; h s + p × s), and its slide h q along the axis moves the
    pairs after it — against the matrix walk."""
    from kinacc.input.loader import load
    from kinacc.solve.kinematics import configuration, pair_screws, screws_at
    from tests.conftest import write

    path = write(tmp_path, """
name: helical
units: {length: mm, angle: rad}
dh:
  convention: distal
  columns: [i, type, theta, d, a, alpha, pitch]
  rows:
    - [1, H, theta1, 40, 25, 0.7, 2.5]
    - [2, R, theta2, 10, 30, -1.1, ~]
    - [3, P, 0.3, d3, 5, 0.4, ~]
motion:
  time: {start: 0, stop: 1, intervals: 4}
  inputs: {0-1: t, 1-2: t, 2-3: t}
""")
    linkage, _ = load(path)
    assert [(p.kind, p.pitch) for p in linkage.pairs] == [("H", 2.5), ("R", 0.0), ("P", 0.0)]
    q = np.random.default_rng(5).uniform(-2, 2, size=(20, 3))
    np.testing.assert_allclose(screws_at(linkage, q), pair_screws(linkage, configuration(linkage, q)[1]),
                               rtol=0, atol=1e-12)
