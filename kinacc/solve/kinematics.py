"""Forward kinematics over the link–pair graph, vectorised over samples.

Given pair variables ``q`` of shape ``(N, n)`` (N samples, n pairs in file order), these
functions give the pose of every link, the screw of every pair in the ground frame, and the
loop or end-effector transforms whose closure the position analysis solves.
"""

from __future__ import annotations

import numpy as np

from ..geometry.transform import apply_screw_motion_z, invert
from ..model.linkage import Linkage, Step


def step_transform(linkage: Linkage, step: Step, q):
    """Transform across one step of a walk: ``parent2child(q)`` or its inverse.

    Parameters
    ----------
    q : ndarray, shape (N, n)

    Returns
    -------
    start2end : ndarray, shape (N, 4, 4)
    """
    pair = linkage.pairs[step.pair]
    T = pair.parent2child(q[:, step.pair])
    return T if step.sign > 0 else invert(T)


def link_poses(linkage: Linkage, q):
    """Pose of every link in the ground frame (along the spanning tree).

    Parameters
    ----------
    q : ndarray, shape (N, n)

    Returns
    -------
    poses : dict of str → ndarray, shape (N, 4, 4)
        ``ground2link`` for each link; the fixed link's is the identity.
    """
    return configuration(linkage, q)[0]


def configuration(linkage: Linkage, q):
    """Link poses and pair axis frames in one walk of the spanning tree.

    A tree step from parent to child passes through the pair's axis frame
    ``ground2parent · before · Z(q)`` on its way to ``ground2child = frame · after``, so the
    frames of those pairs cost nothing extra; the others (reversed steps, chords) are formed
    from their parent's pose.

    Parameters
    ----------
    q : ndarray, shape (N, n)

    Returns
    -------
    poses : dict of str → ndarray, shape (N, 4, 4)
    frames : ndarray, shape (N, n, 4, 4)
        Axis frames (z along the pair's axis), as :func:`pair_axes`.
    """
    q = np.asarray(q, dtype=float)
    N = q.shape[0]
    poses = {linkage.fixed: np.broadcast_to(np.eye(4), (N, 4, 4))}
    frames = [None] * q.shape[1]      # one contiguous stack per pair, stacked at the end
    for step in linkage.tree_steps:
        pair = linkage.pairs[step.pair]
        if step.sign > 0:
            frame = frames[step.pair] = _axis_frame(pair, poses[pair.parent], q[:, step.pair],
                                                    fixed=pair.parent == linkage.fixed)
            poses[pair.child] = frame if pair.after_is_identity else times(frame, pair.after)
        else:
            poses[pair.parent] = poses[pair.child] @ step_transform(linkage, step, q)
    for j, frame in enumerate(frames):
        if frame is None:
            pair = linkage.pairs[j]
            frames[j] = _axis_frame(pair, poses[pair.parent], q[:, j],
                                    fixed=pair.parent == linkage.fixed)
    return poses, np.stack(frames, axis=1)


def times(T, C):
    """``T · C`` for a stack ``T`` (N, 4, 4) and one constant ``C`` (4, 4), as one matrix
    product of the stacked rows (one BLAS call instead of N small ones)."""
    if not T.flags.c_contiguous:
        return T @ C
    return (T.reshape(-1, 4) @ C).reshape(T.shape)


def _axis_frame(pair, ground2parent, q, fixed=False):
    """``ground2parent · before · Z(q)``; ``fixed``: the parent is the fixed link
    (``ground2parent`` is the identity)."""
    start = pair.before if fixed else times(ground2parent, pair.before)
    return apply_screw_motion_z(start, pair.kind, q, pair.pitch)


def pair_axes(linkage: Linkage, q, poses=None):
    """Axis frames of every pair: ``ground2parent · before · Z(q)``; z is the pair's axis.

    Returns
    -------
    frames : ndarray, shape (N, n, 4, 4)
    """
    q = np.asarray(q, dtype=float)
    if poses is None:
        return configuration(linkage, q)[1]
    frames = np.empty(q.shape + (4, 4))
    for j, pair in enumerate(linkage.pairs):
        frames[:, j] = _axis_frame(pair, poses[pair.parent], q[:, j])
    return frames


def pair_screws(linkage: Linkage, frames):
    """Unit screws of the pairs in the ground frame (``theory.md``, conventions).

    R: ``(s ; p × s)``; P: ``(0 ; s)``; H: ``(s ; h s + p × s)``, with ``s`` the z axis of the
    pair frame and ``p`` its origin.

    Parameters
    ----------
    frames : ndarray, shape (N, n, 4, 4)
        From :func:`pair_axes` or :func:`configuration`.

    Returns
    -------
    screws : ndarray, shape (N, n, 6)

    See :func:`screws_at` for the screws at many configurations (it is faster there; this,
    with fewer numpy calls, where there are few — a Newton iteration's one).
    """
    screws = np.empty(frames.shape[:2] + (6,))
    for j, pair in enumerate(linkage.pairs):
        frame = frames[:, j]
        s, p = frame[:, :3, 2], frame[:, :3, 3]
        if pair.kind == "P":
            screws[:, j, :3] = 0.0
            screws[:, j, 3:] = s
            continue
        screws[:, j, :3] = s
        m = screws[:, j, 3:]                                # p × s (+ h s), written in place
        m[:, 0] = p[:, 1] * s[:, 2] - p[:, 2] * s[:, 1]
        m[:, 1] = p[:, 2] * s[:, 0] - p[:, 0] * s[:, 2]
        m[:, 2] = p[:, 0] * s[:, 1] - p[:, 1] * s[:, 0]
        if pair.kind == "H" and pair.pitch:
            m += pair.pitch * s
    return screws


def walk_transform(linkage: Linkage, steps, q):
    """Product of the step transforms along a walk, shape (N, 4, 4)."""
    q = np.asarray(q, dtype=float)
    T = np.broadcast_to(np.eye(4), (q.shape[0], 4, 4))
    for step in steps:
        T = T @ step_transform(linkage, step, q)
    return T


# --- structure of arrays ---------------------------------------------------------------------
# A pose as its twelve entries R[i][j], p[i], each an array over the samples or a Python float
# where it is still constant (the fixed link's identity, a chain's first constant factors).
# Right-multiplying by a constant transform is then a few multiply-adds per entry, with the
# terms whose coefficient is 0 skipped — several times faster in numpy than stacked 4 × 4
# products, which move whole matrices through memory for every factor.
_IDENTITY = ([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [0.0, 0.0, 0.0])


def _sum_of(terms, start=0.0):
    """``start + Σ coef · x`` over ``terms`` (coef, x), skipping coef = 0 and not multiplying
    by ±1."""
    out = start
    for coef, x in terms:
        if coef == 0.0:
            continue
        term = x if coef == 1.0 else (-x if coef == -1.0 else coef * x)
        out = term if isinstance(out, float) and out == 0.0 else out + term
    return out


def _times_constant(pose, C):
    """``pose · C`` for a constant transform ``C`` (4, 4)."""
    R, p = pose
    rows = [[_sum_of([(C[0, j], r[0]), (C[1, j], r[1]), (C[2, j], r[2])]) for j in range(4)]
            for r in R]
    return [row[:3] for row in rows], [rows[i][3] + p[i] for i in range(3)]


def _times_z(pose, kind, q, pitch):
    """``pose · Z(q)`` (:func:`kinacc.geometry.transform.screw_motion_z`): a rotation about z mixes the
    first two columns, a translation d along z adds ``d`` times the third to the origin."""
    R, p = pose
    if kind != "P":
        c, s = np.cos(q), np.sin(q)
        R = [[r[0] * c + r[1] * s, r[1] * c - r[0] * s, r[2]] for r in R]
    d = q if kind == "P" else (pitch * q if kind == "H" and pitch else None)
    if d is not None:
        p = [p[i] + d * R[i][2] for i in range(3)]
    return R, p


def tree_frames(linkage: Linkage, q):
    """Link poses and pair axis frames as structures of arrays, from one walk of the spanning
    tree (what :func:`screws_at` and the batched Newton iteration of
    :mod:`kinacc.solve.batch` read).

    A tree step parent → child passes through the pair's axis frame
    ``F = ground2parent · before · Z(q)`` to ``ground2child = F · after``; a reversed step finds
    ``F = ground2child · after⁻¹`` and goes on to ``ground2parent = F · Z(−q) · before⁻¹``
    (``Z(q)⁻¹ = Z(−q)``: rotation and translation about one axis commute); a chord's frame is
    formed from its parent's pose.

    Parameters
    ----------
    q : ndarray, shape (N, n)

    Returns
    -------
    poses : dict of str → (R, p)
        ``ground2link`` of every link, ``R[i][j]`` and ``p[i]`` arrays over the samples (or
        floats where constant).
    frames : list of (R, p)
        The axis frame of every pair, in file order.
    """
    q = np.asarray(q, dtype=float)
    n = q.shape[1]
    poses = {linkage.fixed: _IDENTITY}
    frames = [None] * n
    for step in linkage.tree_steps:
        pair = linkage.pairs[step.pair]
        x = q[:, step.pair]
        if step.sign > 0:
            frame = _times_z(_times_constant(poses[pair.parent], pair.before), pair.kind, x, pair.pitch)
            frames[step.pair] = frame
            poses[pair.child] = frame if pair.after_is_identity else _times_constant(frame, pair.after)
        else:
            frame = _times_constant(poses[pair.child], invert(pair.after))
            frames[step.pair] = frame
            poses[pair.parent] = _times_constant(_times_z(frame, pair.kind, -x, pair.pitch),
                                                 invert(pair.before))
    for j, frame in enumerate(frames):
        if frame is None:
            pair = linkage.pairs[j]
            frames[j] = _times_z(_times_constant(poses[pair.parent], pair.before), pair.kind,
                                 q[:, j], pair.pitch)
    return poses, frames


def screws_of_frames(linkage: Linkage, frames, N: int):
    """The pair screws ``(s ; p × s)``, ``(0 ; s)`` or ``(s ; h s + p × s)`` (``theory.md``) of
    :func:`tree_frames`' axis frames (``s`` the z axis, ``p`` the origin), shape (N, n, 6)."""
    screws = np.empty((N, len(frames), 6))
    for j, (pair, (R, p)) in enumerate(zip(linkage.pairs, frames)):
        s = [R[0][2], R[1][2], R[2][2]]
        if pair.kind == "P":
            screws[:, j, :3] = 0.0
            for i in range(3):
                screws[:, j, 3 + i] = s[i]
            continue
        m = [p[1] * s[2] - p[2] * s[1], p[2] * s[0] - p[0] * s[2], p[0] * s[1] - p[1] * s[0]]
        for i in range(3):
            screws[:, j, i] = s[i]
            screws[:, j, 3 + i] = m[i] + pair.pitch * s[i] if pair.kind == "H" and pair.pitch else m[i]
    return screws


def screws_at(linkage: Linkage, q):
    """The pair screws at configurations ``q`` — :func:`pair_screws` of :func:`configuration`'s
    frames — from one walk of the spanning tree with poses as structures of arrays
    (:func:`tree_frames`, :func:`screws_of_frames`): half the time for stacks of thousands of
    samples, more numpy calls for one.

    Parameters
    ----------
    q : ndarray, shape (N, n)

    Returns
    -------
    screws : ndarray, shape (N, n, 6)
    """
    q = np.asarray(q, dtype=float)
    return screws_of_frames(linkage, tree_frames(linkage, q)[1], q.shape[0])
