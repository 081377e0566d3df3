"""Screw algebra: pair screws, the Lie product, twists and accelerations at points.

Conventions (``theory.md``): every vector is in the ground frame; a screw or velocity state is
the 6-vector ``(ω ; v_O)`` — primary (angular) part first, then the dual part, the velocity of
the point coinciding with the origin O. All functions accept stacks: arrays of shape
``(..., 6)`` and ``(..., 3)`` broadcast together, so one call serves every sample.
"""

from __future__ import annotations

import numpy as np

#: Pair kinds with one degree of freedom.
REVOLUTE, PRISMATIC, HELICAL = "R", "P", "H"


def cross(a, b):
    """``a × b`` over the last axis (size 3), broadcasting like :func:`numpy.cross` but
    without its per-call conversions — it is the innermost operation of every stage."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def revolute_screw(s, p):
    """Unit screw of a revolute pair, ``$ = (s ; p × s)``.

    Parameters
    ----------
    s : array-like, shape (..., 3)
        Unit vector along the axis.
    p : array-like, shape (..., 3)
        Any point on the axis.

    Returns
    -------
    screw : ndarray, shape (..., 6)
    """
    return helical_screw(s, p, 0.0)


def prismatic_screw(s):
    """Unit screw of a prismatic pair, ``$ = (0 ; s)``.

    Parameters
    ----------
    s : array-like, shape (..., 3)
        Unit vector along the direction of sliding.

    Returns
    -------
    screw : ndarray, shape (..., 6)
    """
    s = np.asarray(s, dtype=float)
    return np.concatenate([np.zeros_like(s), s], axis=-1)


def helical_screw(s, p, h):
    """Screw of a helical pair of pitch ``h``, ``$ = (s ; h s + p × s)``.

    Parameters
    ----------
    s : array-like, shape (..., 3)
        Unit vector along the axis.
    p : array-like, shape (..., 3)
        Any point on the axis.
    h : float or array-like, shape (...)
        Pitch, length per radian.

    Returns
    -------
    screw : ndarray, shape (..., 6)
    """
    s = np.asarray(s, dtype=float)
    p = np.asarray(p, dtype=float)
    h = np.asarray(h, dtype=float)[..., None]
    s, p = np.broadcast_arrays(s, p)
    return np.concatenate([s, h * s + cross(p, s)], axis=-1)


def pair_screw(kind, s, p, h=0.0):
    """Unit screw of a one-freedom pair of ``kind`` R, P or H (see the functions above)."""
    if kind == PRISMATIC:
        return prismatic_screw(s)
    if kind == REVOLUTE:
        return revolute_screw(s, p)
    if kind == HELICAL:
        return helical_screw(s, p, h)
    raise ValueError(f"unknown pair kind {kind!r}")


def lie_product(a, b):
    """Lie product of two screws, ``[(ω1 ; v1), (ω2 ; v2)] = (ω1 × ω2 ; ω1 × v2 − ω2 × v1)``.

    Parameters
    ----------
    a, b : array-like, shape (..., 6)

    Returns
    -------
    product : ndarray, shape (..., 6)
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    w1, v1 = a[..., :3], a[..., 3:]
    w2, v2 = b[..., :3], b[..., 3:]
    return np.concatenate([cross(w1, w2), cross(w1, v2) - cross(w2, v1)], axis=-1)


def lie_screw(rate_screws):
    """Lie screw of a chain, ``L = Σ_{i<k} [ω_i $_i , ω_k $_k]`` (``theory.md``, serial chain).

    The Lie product is bilinear, so ``L = Σ_k [B_k, r_k]`` with ``B_k = Σ_{i<k} r_i`` and
    ``r_k = ω_k $_k``; every cross product in it is an antisymmetric part of the one matrix
    ``M = Σ_k B_k r_kᵀ`` (a batched matrix product):
    ``Σ_k B_k^ω × r_k^ω = axial(M_ωω)`` and
    ``Σ_k (B_k^ω × r_k^v − r_k^ω × B_k^v) = axial(M_ωv − M_vωᵀ)``,
    with ``axial(X) = (X_12 − X_21, X_20 − X_02, X_01 − X_10)``.

    Parameters
    ----------
    rate_screws : array-like, shape (..., n, 6)
        The joint rate times the joint screw, ``ω_i $_i``, in chain order.

    Returns
    -------
    L : ndarray, shape (..., 6)
    """
    r = np.asarray(rate_screws, dtype=float)
    n = r.shape[-2]
    before = np.tril(np.ones((n, n)), -1) @ r                # B_k = Σ_{i<k} r_i
    M = np.swapaxes(before, -1, -2) @ r                      # M[b, c] = Σ_k B_kb r_kc
    angular = M[..., :3, :3]
    dual = M[..., :3, 3:] - np.swapaxes(M[..., 3:, :3], -1, -2)
    L = np.empty(r.shape[:-2] + (6,))
    for out, X in ((L[..., :3], angular), (L[..., 3:], dual)):
        out[..., 0] = X[..., 1, 2] - X[..., 2, 1]
        out[..., 1] = X[..., 2, 0] - X[..., 0, 2]
        out[..., 2] = X[..., 0, 1] - X[..., 1, 0]
    return L


def point_velocity(V, P):
    """Velocity of the point P of a body with velocity state ``V = (ω ; v_O)``:
    ``v_P = v_O + ω × (P − O)``.

    Parameters
    ----------
    V : array-like, shape (..., 6)
    P : array-like, shape (..., 3)
        The point, ground frame.

    Returns
    -------
    v_P : ndarray, shape (..., 3)
    """
    V = np.asarray(V, dtype=float)
    return V[..., 3:] + cross(V[..., :3], P)


def twist_at_point(V, P):
    """The velocity state ``V`` reduced at point P instead of O: ``(ω ; v_O + ω × P)``."""
    V = np.asarray(V, dtype=float)
    return np.concatenate([V[..., :3] + 0.0 * np.asarray(P, float), point_velocity(V, P)], axis=-1)


def reduced_acceleration(omega, v_P, alpha, a_P, P):
    """Reduced acceleration state ``A_R = (α ; a_O − ω × v_O)`` from a point's kinematics.

    The point P of the body has velocity ``v_P`` and acceleration ``a_P``; O is the ground
    origin, so ``v_O = v_P − ω × P`` and ``a_O = a_P − α × P + ω × (ω × P)`` …
    (``a_P = a_O + α × (P − O) + ω × (ω × (P − O))`` solved for ``a_O``).

    Parameters
    ----------
    omega, v_P, alpha, a_P, P : array-like, shape (..., 3)

    Returns
    -------
    A_R : ndarray, shape (..., 6)
    """
    omega, v_P, alpha, a_P, P = (np.asarray(x, dtype=float) for x in (omega, v_P, alpha, a_P, P))
    v_O = v_P - cross(omega, P)
    a_O = a_P - cross(alpha, P) - cross(omega, cross(omega, P))
    alpha = alpha + 0.0 * a_O
    return np.concatenate([alpha, a_O - cross(omega, v_O)], axis=-1)


def velocity_state(omega, v_P, P):
    """Velocity state ``V = (ω ; v_O)`` from a point's velocity, ``v_O = v_P − ω × P``."""
    omega, v_P, P = (np.asarray(x, dtype=float) for x in (omega, v_P, P))
    v_O = v_P - cross(omega, P)
    return np.concatenate([omega + 0.0 * v_O, v_O], axis=-1)


def point_acceleration(V, A_R, P):
    """Acceleration of the point P of a body from its velocity and reduced acceleration states.

    ``a_P = a_O + α × (P − O) + ω × (ω × (P − O))`` with ``a_O = A_R.dual + ω × v_O``
    (``theory.md``, reduced acceleration state).

    Parameters
    ----------
    V : array-like, shape (..., 6)
        Velocity state ``(ω ; v_O)``.
    A_R : array-like, shape (..., 6)
        Reduced acceleration state ``(α ; a_O − ω × v_O)``.
    P : array-like, shape (..., 3)

    Returns
    -------
    a_P : ndarray, shape (..., 3)
    """
    V = np.asarray(V, dtype=float)
    A_R = np.asarray(A_R, dtype=float)
    omega, v_O = V[..., :3], V[..., 3:]
    alpha = A_R[..., :3]
    a_O = A_R[..., 3:] + cross(omega, v_O)
    return a_O + cross(alpha, P) + cross(omega, cross(omega, P))
