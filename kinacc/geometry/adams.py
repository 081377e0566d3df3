"""The "Adams-style" joint angular acceleration and its difference from the relative one.

MSC Adams and SolidWorks Motion print, by default, for the pair that joins link i to link k,
the magnitude of ``α#_ik = α_k^abs − α_i^abs = d/dt|ground (ω_ik s_ik)``. Differentiating the
relative angular velocity in the ground instead of in link i adds a term perpendicular to the
axis (``theory.md``, the Adams-style joint acceleration):

    α# = α s + Ω_i × (ω s),      E = α# − α s = Ω_i × (ω s) ⟂ s,

with ``Ω_i`` the absolute angular velocity of the parent link i and ``s`` the unit axis.
Prismatic pairs have no angular part (``s``'s angular part is 0), hence ``α# = 0``.
"""

from __future__ import annotations

import numpy as np

from .screw import cross


def adams_style(alpha, omega, axis, omega_parent, rate_axis=None):
    """Adams-style joint angular acceleration vector ``α# = α s + Ω_i × (ω s)``.

    Precondition: ``axis`` is the angular part of the pair's unit screw in the ground frame
    (zero for a prismatic pair), ``omega_parent`` the parent link's absolute angular velocity.

    Parameters
    ----------
    alpha, omega : array-like, shape (...)
        Relative joint acceleration and rate.
    axis : array-like, shape (..., 3)
    omega_parent : array-like, shape (..., 3)
    rate_axis : array-like, shape (..., 3), optional
        ``ω s`` if already computed.

    Returns
    -------
    alpha_sharp : ndarray, shape (..., 3)
    """
    axis = np.asarray(axis, dtype=float)
    rate = np.asarray(omega, dtype=float)[..., None] * axis if rate_axis is None else rate_axis
    return np.asarray(alpha, dtype=float)[..., None] * axis + cross(omega_parent, rate)


def perpendicular_difference(alpha_sharp, alpha, axis):
    """``E = α# − α s``, the part of the Adams-style vector the relative one does not have."""
    return np.asarray(alpha_sharp) - np.asarray(alpha)[..., None] * np.asarray(axis)


def composed_relative(axes, rates, accelerations):
    """Relative angular velocity and acceleration of a joint composed of rotations
    (:mod:`kinacc.model.composition`: an S or U joint), from its components.

    Component k turns at ``ω_k`` about ``e_k`` (ground frame), ``e_1`` fixed in the parent and
    ``e_k`` turning relative to it with the components before it, so

        ω_rel = Σ_k ω_k e_k,     α_rel = d/dt|parent ω_rel = Σ_k α_k e_k + Σ_{i<k} ω_i e_i × ω_k e_k;

    the Adams-style vector is then ``α# = α_rel + Ω_parent × ω_rel`` (:func:`adams_style`'s
    formula with ``ω s`` replaced by ``ω_rel``).

    Parameters
    ----------
    axes : array-like, shape (..., k, 3)
    rates, accelerations : array-like, shape (..., k)

    Returns
    -------
    omega_rel, alpha_rel : ndarray, shape (..., 3)
    """
    rate_axes = np.asarray(rates, dtype=float)[..., None] * np.asarray(axes, dtype=float)
    omega = rate_axes.sum(axis=-2)
    alpha = (np.asarray(accelerations, dtype=float)[..., None] * axes).sum(axis=-2)
    turned = np.zeros_like(omega)
    for k in range(rate_axes.shape[-2]):
        alpha = alpha + cross(turned, rate_axes[..., k, :])
        turned = turned + rate_axes[..., k, :]
    return omega, alpha
