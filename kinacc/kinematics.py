"""Forward kinematics over the link–pair graph, vectorised over samples.

Given pair variables ``q`` of shape ``(N, n)`` (N samples, n pairs in file order), these
functions give the pose of every link, the screw of every pair in the ground frame, and the
loop or end-effector transforms whose closure the position analysis solves.
"""

from __future__ import annotations

import numpy as np

from .model import Linkage, Step
from .transform import apply_screw_motion_z, invert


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
    poses, frames = walk(linkage, q)
    return poses, np.stack(frames, axis=1)


def walk(linkage: Linkage, q):
    """:func:`configuration` with the axis frames as a list of n stacks (N, 4, 4), one per pair
    in file order — each contiguous, as the stages that read them prefer."""
    q = np.asarray(q, dtype=float)
    N = q.shape[0]
    poses = {linkage.fixed: np.broadcast_to(np.eye(4), (N, 4, 4))}
    frames = [None] * q.shape[1]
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
    return poses, frames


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
    frames : ndarray, shape (N, n, 4, 4), or list of n ndarrays of shape (N, 4, 4)
        From :func:`pair_axes` or :func:`configuration` (an array), or :func:`walk` (a list).

    Returns
    -------
    screws : ndarray, shape (N, n, 6)
    """
    if not isinstance(frames, list):
        frames = [frames[:, j] for j in range(frames.shape[1])]
    screws = np.empty((frames[0].shape[0], len(frames), 6))
    for j, (pair, frame) in enumerate(zip(linkage.pairs, frames)):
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
