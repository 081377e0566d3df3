"""Screw algebra against its definitions, on random stacks (seeded)."""

import numpy as np

from kinacc.screw import cross, lie_product, lie_screw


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
