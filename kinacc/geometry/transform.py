"""Rigid transforms: elementary DH factors, rotations, the screw exponential and logarithm.

Homogeneous transforms are arrays of shape ``(..., 4, 4)``; ``A2B`` names a transform that maps
coordinates in frame B to frame A (pytransform3d's habit). Twists are ``(ω ; v)``, see
:mod:`kinacc.geometry.screw`. Every function is vectorised over leading axes.
"""

from __future__ import annotations

import numpy as np


def _stack(shape):
    T = np.zeros(tuple(shape) + (4, 4))
    T[..., 0, 0] = T[..., 1, 1] = T[..., 2, 2] = T[..., 3, 3] = 1.0
    return T


def identity(shape=()):
    """Identity transform(s), shape ``shape + (4, 4)``."""
    return _stack(shape)


def rot_x(angle):
    """``RotX(angle)`` as a 4×4 transform; ``angle`` of shape (...)."""
    angle = np.asarray(angle, dtype=float)
    T = _stack(angle.shape)
    c, s = np.cos(angle), np.sin(angle)
    T[..., 1, 1] = c
    T[..., 1, 2] = -s
    T[..., 2, 1] = s
    T[..., 2, 2] = c
    return T


def rot_z(angle):
    """``RotZ(angle)`` as a 4×4 transform; ``angle`` of shape (...)."""
    angle = np.asarray(angle, dtype=float)
    T = _stack(angle.shape)
    c, s = np.cos(angle), np.sin(angle)
    T[..., 0, 0] = c
    T[..., 0, 1] = -s
    T[..., 1, 0] = s
    T[..., 1, 1] = c
    return T


def trans_x(length):
    """``TransX(length)``; ``length`` of shape (...)."""
    length = np.asarray(length, dtype=float)
    T = _stack(length.shape)
    T[..., 0, 3] = length
    return T


def trans_z(length):
    """``TransZ(length)``; ``length`` of shape (...)."""
    length = np.asarray(length, dtype=float)
    T = _stack(length.shape)
    T[..., 2, 3] = length
    return T


def screw_motion_z(kind, q, pitch=0.0):
    """The motion of a one-freedom pair about the local z axis.

    R: ``RotZ(q)``; P: ``TransZ(q)``; H: ``RotZ(q) · TransZ(h q)`` (pitch ``h``).

    Parameters
    ----------
    kind : {"R", "P", "H"}
    q : array-like, shape (...)
        Pair variable (rad for R and H, length for P).
    pitch : float
        Length per radian, H only.

    Returns
    -------
    T : ndarray, shape (..., 4, 4)
    """
    q = np.asarray(q, dtype=float)
    if kind == "P":
        return trans_z(q)
    T = rot_z(q)
    if kind == "H":
        T[..., 2, 3] = pitch * q
    return T


def apply_screw_motion_z(T, kind, q, pitch=0.0):
    """``T · Z(q)`` without forming ``Z(q)`` (:func:`screw_motion_z`): a rotation about z mixes
    the first two columns, ``(x, y) → (x cos q + y sin q, −x sin q + y cos q)``, and a
    translation along z adds ``q`` (or ``h q``) times the third column to the fourth.

    Parameters
    ----------
    T : ndarray, shape (..., 4, 4)
    q : ndarray, shape (...)

    Returns
    -------
    T_Z : ndarray, shape (..., 4, 4)
        A new array.
    """
    q = np.asarray(q, dtype=float)
    out = np.array(np.broadcast_to(T, q.shape + (4, 4)))
    if kind != "P":
        c, s = np.cos(q)[..., None], np.sin(q)[..., None]
        x, y = out[..., :, 0].copy(), out[..., :, 1]
        out[..., :, 0] = x * c + y * s
        out[..., :, 1] = y * c - x * s
    if kind == "P":
        out[..., :, 3] += q[..., None] * out[..., :, 2]
    elif kind == "H" and pitch:
        out[..., :, 3] += (pitch * q)[..., None] * out[..., :, 2]
    return out


def from_rotation_translation(R, p):
    """Transform with rotation ``R`` (..., 3, 3) and translation ``p`` (..., 3)."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = _stack(shape)
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    return T


def axis_frame(axis, point) -> np.ndarray:
    """A frame with z along the unit vector ``axis`` and origin at ``point``.

    x is the ground axis least aligned with ``axis``, made perpendicular (deterministic): the
    pair frames of the ``pairs:`` form, of URDF joints and of joint compositions.

    Returns
    -------
    frame : ndarray, shape (4, 4)
    """
    z = np.asarray(axis, dtype=float)
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = helper - np.dot(helper, z) * z
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return from_rotation_translation(np.stack([x, y, z], axis=-1), np.asarray(point, dtype=float))


def invert(A2B):
    """Inverse of a rigid transform: ``B2A = [[Rᵀ, −Rᵀ p], [0, 1]]``."""
    A2B = np.asarray(A2B, dtype=float)
    R = A2B[..., :3, :3]
    p = A2B[..., :3, 3]
    Rt = np.swapaxes(R, -1, -2)
    return from_rotation_translation(Rt, -np.einsum("...ij,...j->...i", Rt, p))


def skew(w):
    """The cross-product matrix ``[w]`` with ``[w] x = w × x``; w of shape (..., 3)."""
    w = np.asarray(w, dtype=float)
    S = np.zeros(w.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -w[..., 2], w[..., 1]
    S[..., 1, 0], S[..., 1, 2] = w[..., 2], -w[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -w[..., 1], w[..., 0]
    return S


def rotation_about_axis(axis, angle):
    """Rodrigues' formula ``R = I + sin φ [s] + (1 − cos φ) [s]²`` for a unit axis ``s``.

    Parameters
    ----------
    axis : array-like, shape (..., 3)
        Unit vector.
    angle : array-like, shape (...)

    Returns
    -------
    R : ndarray, shape (..., 3, 3)
    """
    angle = np.asarray(angle, dtype=float)[..., None, None]
    S = skew(axis)
    return np.eye(3) + np.sin(angle) * S + (1.0 - np.cos(angle)) * (S @ S)


def adjoint(A2B):
    """Adjoint map of a transform acting on ``(ω ; v)`` twists: ``(R ω ; p × R ω + R v)``.

    Returns
    -------
    Ad : ndarray, shape (..., 6, 6)
        ``[[R, 0], [[p] R, R]]``.
    """
    A2B = np.asarray(A2B, dtype=float)
    R = A2B[..., :3, :3]
    P = skew(A2B[..., :3, 3])
    Ad = np.zeros(A2B.shape[:-2] + (6, 6))
    Ad[..., :3, :3] = R
    Ad[..., 3:, 3:] = R
    Ad[..., 3:, :3] = P @ R
    return Ad


def transform_screw(A2B, screw_B):
    """Express a screw given in frame B in frame A: ``Ad(A2B) $``, without forming 6×6 matrices.

    Parameters
    ----------
    A2B : array-like, shape (..., 4, 4)
    screw_B : array-like, shape (..., 6)

    Returns
    -------
    screw_A : ndarray, shape (..., 6)
    """
    A2B = np.asarray(A2B, dtype=float)
    screw_B = np.asarray(screw_B, dtype=float)
    R = A2B[..., :3, :3]
    p = A2B[..., :3, 3]
    w = np.einsum("...ij,...j->...i", R, screw_B[..., :3])
    v = np.einsum("...ij,...j->...i", R, screw_B[..., 3:])
    return np.concatenate([w, np.cross(p, w) + v], axis=-1)


def log_transform(A2B):
    """Twist ``ξ = (ω ; v)`` with ``exp([ξ]) = A2B`` (the principal logarithm of SE(3)).

    With ``θ`` the rotation angle and ``ω`` the rotation vector (``|ω| = θ ≤ π``):
    ``v = G(θ)⁻¹ p``, ``G⁻¹ = I − [ω]/2 + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [ω]²``.
    Used for the Newton step on the pose error; exact at ``θ → 0``.

    Parameters
    ----------
    A2B : array-like, shape (..., 4, 4)

    Returns
    -------
    twist : ndarray, shape (..., 6)
    """
    A2B = np.asarray(A2B, dtype=float)
    R = A2B[..., :3, :3]
    p = A2B[..., :3, 3]
    omega = rotation_vector(R)
    theta = np.linalg.norm(omega, axis=-1)
    W = skew(omega)
    with np.errstate(divide="ignore", invalid="ignore"):
        half = theta / 2.0
        coef = (1.0 - half / np.tan(half)) / theta**2
    small = theta < 1e-6
    coef = np.where(small, 1.0 / 12.0 + theta**2 / 720.0, coef)
    Ginv = np.eye(3) - 0.5 * W + coef[..., None, None] * (W @ W)
    v = np.einsum("...ij,...j->...i", Ginv, p)
    return np.concatenate([omega, v], axis=-1)


def rotation_vector(R):
    """Rotation vector ``θ s`` of a rotation matrix, robust near 0 and near π.

    Parameters
    ----------
    R : array-like, shape (..., 3, 3)

    Returns
    -------
    omega : ndarray, shape (..., 3)
    """
    R = np.asarray(R, dtype=float)
    cos_t = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    theta = np.arccos(cos_t)
    axial = np.stack([R[..., 2, 1] - R[..., 1, 2],
                      R[..., 0, 2] - R[..., 2, 0],
                      R[..., 1, 0] - R[..., 0, 1]], axis=-1)  # = 2 sin θ s
    sin_t = np.sin(theta)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(theta < 1e-8, 0.5 + theta**2 / 12.0, theta / (2.0 * sin_t))
    omega = factor[..., None] * axial
    # Near π, sin θ → 0 and the axial vector loses precision: use the symmetric part.
    near_pi = theta > np.pi - 1e-4
    if np.any(near_pi):
        B = (R[near_pi] + np.swapaxes(R[near_pi], -1, -2)) / 2.0 - cos_t[near_pi][..., None, None] * np.eye(3)
        B = B / (1.0 - cos_t[near_pi])[..., None, None]  # = s sᵀ
        k = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        s = np.take_along_axis(B, k[..., None, None], axis=-2)[..., 0, :]
        s = s / np.linalg.norm(s, axis=-1, keepdims=True)
        sign = np.sign(np.sum(s * axial[near_pi], axis=-1))
        sign = np.where(sign == 0, 1.0, sign)
        omega[near_pi] = (sign * theta[near_pi])[..., None] * s
    return omega


def rotation_from_rpy(roll, pitch, yaw):
    """``R = RotZ(yaw) · RotY(pitch) · RotX(roll)`` (fixed-axis X-Y-Z roll-pitch-yaw)."""
    return _rz(yaw) @ _ry(pitch) @ _rx(roll)


def _rx(a):
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def _ry(a):
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _rz(a):
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


#: Elementary rotations by axis letter, for Euler-angle sequences.
ELEMENTARY_ROTATION = {"x": _rx, "y": _ry, "z": _rz}


def orthonormality_error(R):
    """Largest entry of ``|Rᵀ R − I|``, and ``det R`` (a proper rotation has 0 and +1)."""
    R = np.asarray(R, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):  # huge entries: deviation inf, refused
        return float(np.max(np.abs(R.T @ R - np.eye(3)))), float(np.linalg.det(R))
