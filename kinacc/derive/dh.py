"""A Denavit–Hartenberg table of a serial chain, from its pair axes in the zero configuration.

Every pair axis of the chain at ``q = 0`` is a line (unit ``z_i`` through ``o_i``, ground frame).
Consecutive lines ``i``, ``i+1`` have a common normal: feet ``f_i`` on line i and ``g_i`` on line
i+1, unit ``x_i`` from the first to the second (``±z_i × z_{i+1}`` where they intersect, the sense
nearer ``x_{i-1}``), length
``a_i = |g_i − f_i|`` and twist ``α_i = atan2((z_i × z_{i+1})·x_i, z_i·z_{i+1})``. Parallel lines
have a family of normals: the one through the previous foot is taken, so that ``d = 0`` there.
The DH frames sit on these normals:

* **proximal** (Craig: ``T_{i-1,i} = RotX(α_{i-1}) TransX(a_{i-1}) RotZ(θ_i) TransZ(d_i)``): frame
  i on line i at ``f_i`` with x along the normal to line i+1;
* **distal** (classic: ``T_{i-1,i} = RotZ(θ_i) TransZ(d_i) TransX(a_i) RotX(α_i)``): frame i on
  line i+1 at ``g_i`` with x along the normal from line i;
* in both, frame 0 is on line 1 at the foot of the ground origin (``a_0 = α_0 = 0``); frame n
  is on line n at the foot of the end-effector origin (proximal) or, distal, at the
  end-effector origin with ``a_n`` its distance from line n (:func:`dh_table`).

Then ``θ_i = q_i + (angle from x_{i-1} to x_i about the joint axis)`` and ``d_i`` is the offset
along it between the feet (for a P pair, ``d_i = q_i + offset``). Frame 0 in the ground frame is
the table's ``base`` and the end-effector frame in frame n its ``tool``, so every serial chain of
R and P pairs has a table; a closed linkage or a helical pair has none here (refused).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.errors import InputError
from ..core.record import frozen
from ..geometry.transform import from_rotation_translation, invert
from ..solve.kinematics import link_poses


@frozen
class Row:
    """One joint row: its pair, type, constant offsets of θ and d, and the normal after it."""

    name: str
    kind: str
    theta: float
    d: float
    a: float
    alpha: float


@frozen
class Table:
    """A DH table (``convention``), with ``base`` (frame 0 in the ground frame) and ``tool``
    (the end-effector frame in frame n)."""

    convention: str
    rows: tuple
    base: np.ndarray
    tool: np.ndarray


def _normal(za, oa, zb, ob, ref, prev_x, eps):
    """Common normal of lines (za, oa) and (zb, ob): f, g, x, a, alpha (module docstring)."""
    c = np.cross(za, zb)
    if np.linalg.norm(c) > 1e-9:
        b, w = float(za @ zb), oa - ob
        d, e = float(za @ w), float(zb @ w)
        s, u = (b * e - d) / (1 - b * b), (e - b * d) / (1 - b * b)
        f, g = oa + s * za, ob + u * zb
    else:
        f = oa + float((ref - oa) @ za) * za
        g = ob + float((f - ob) @ zb) * zb
    a = float(np.linalg.norm(g - f))
    if a > eps:
        x = (g - f) / a
    elif np.linalg.norm(c) > 1e-9:       # intersecting: ±z_a × z_b, the sense nearer prev_x
        x = c / np.linalg.norm(c)
        x = -x if float(x @ prev_x) < 0 else x
        a = 0.0
        g = f
    else:
        x = prev_x - float(prev_x @ za) * za
        x /= np.linalg.norm(x)
        a = 0.0
        g = f
    alpha = math.atan2(float(np.cross(za, zb) @ x), float(za @ zb))
    return f, g, x, a, alpha


def _angle(x_from, x_to, z) -> float:
    return math.atan2(float(np.cross(x_from, x_to) @ z), float(x_from @ x_to))


def _frame(x, z, origin):
    return from_rotation_translation(np.stack([x, np.cross(z, x), z], axis=-1), origin)


def _clean(value: float, eps: float) -> float:
    return 0.0 if abs(value) < eps else value


def chain_axes(linkage):
    """The axes (z, o) of the pairs in chain order at ``q = 0`` and the end-effector frame.

    Raises
    ------
    InputError
        Not a serial chain from the fixed link through every pair, or a helical pair.
    """
    if linkage.is_closed or linkage.end_effector is None:
        raise InputError(f"{linkage.name} is not a serial arm (a closed linkage or no "
                         "end-effector): export-dh writes the table of a serial chain")
    path = linkage.end_effector_path
    if [s.pair for s in path] != list(range(len(linkage.pairs))) or any(s.sign < 0 for s in path):
        raise InputError(f"the pairs of {linkage.name} are not one chain from the fixed link to "
                         "the end-effector in file order; no DH table")
    helical = [p.name for p in linkage.pairs if p.kind == "H"]
    if helical:
        raise InputError(f"pair {helical[0]} is helical: export-dh writes R and P pairs only")
    poses = link_poses(linkage, np.zeros((1, len(linkage.pairs))))
    axes = []
    for pair in linkage.pairs:
        F = poses[pair.parent][0] @ pair.before
        axes.append((F[:3, 2] / np.linalg.norm(F[:3, 2]), F[:3, 3], F))
    end = poses[linkage.end_effector][0] @ linkage.tool
    return axes, end


def _perpendicular(candidates, z):
    """The first of ``candidates`` not parallel to ``z``, made perpendicular to it (unit)."""
    for x in candidates:
        x = x - float(x @ z) * z
        if np.linalg.norm(x) > 1e-6:
            return x / np.linalg.norm(x)
    raise AssertionError("no direction perpendicular to z among the candidates")  # pragma: no cover


def dh_table(linkage, convention: str) -> Table:
    """The DH table of a serial ``linkage`` in ``convention`` (``"proximal"`` or ``"distal"``).

    Frame 0 is on the first axis at the foot of the ground origin, its x the ground x (or y)
    made perpendicular to the axis; frame n is on the last axis at the foot of the end-effector
    origin, its x the end-effector's x (or y) made perpendicular: the ``base`` and ``tool``
    frames are then the identity wherever the robot's frames allow (a table as a textbook has it).
    """
    axes, end = chain_axes(linkage)
    n = len(axes)
    eps = 1e-10 * linkage.length_scale
    z = [a[0] for a in axes]
    o = [a[1] for a in axes]
    p0 = o[0] - float(o[0] @ z[0]) * z[0]
    x0 = _perpendicular((np.eye(3)[0], np.eye(3)[1]), z[0])
    pE = o[-1] + float((end[:3, 3] - o[-1]) @ z[-1]) * z[-1]
    normals, ref, prev_x = [], p0, x0
    for i in range(n - 1):
        N = _normal(z[i], o[i], z[i + 1], o[i + 1], ref, prev_x, eps)
        normals.append(N)
        ref, prev_x = N[1], N[2]
    xE = _perpendicular((end[:3, 0], end[:3, 1]), z[-1])
    last_a, last_alpha, zE = 0.0, 0.0, z[-1]
    reach = end[:3, 3] - pE
    if convention == "distal" and np.linalg.norm(reach) > eps:
        # the distal row n may carry the end-effector's offset from the last axis: a_n along
        # x_n towards the end-effector origin, and α_n if its z is perpendicular to x_n
        xE = reach / np.linalg.norm(reach)
        last_a = float(np.linalg.norm(reach))
        if abs(float(end[:3, 2] @ xE)) < 1e-9:
            last_alpha = math.atan2(float(np.cross(z[-1], end[:3, 2]) @ xE), float(z[-1] @ end[:3, 2]))
            zE = end[:3, 2] - float(end[:3, 2] @ xE) * xE
            zE /= np.linalg.norm(zE)
    xs = [x0] + [N[2] for N in normals] + [xE]               # x of frames 0 … n
    rows = []
    for i in range(n):                                      # row i + 1 (pair i in file order)
        start = p0 if i == 0 else normals[i - 1][1]         # where the axis is entered
        foot = normals[i][0] if i < n - 1 else pE           # where it is left
        a, alpha = (normals[i][3], normals[i][4]) if i < n - 1 else (last_a, last_alpha)
        theta = _angle(xs[i], xs[i + 1], z[i])
        d = float((foot - start) @ z[i])
        pair = linkage.pairs[i]
        rows.append(Row(pair.name, pair.kind, _clean(theta, 1e-13), _clean(d, eps),
                        _clean(a, eps), _clean(alpha, 1e-13)))
    # Both conventions share frame 0, and so these numbers (a proximal row i holds a_i, α_i "as
    # printed", used by row i + 1; a distal row its own a_i, α_i) but for the distal last row.
    base, last = _frame(x0, z[0], p0), _frame(xE, zE, pE + last_a * xE)
    return Table(convention, tuple(rows), base, invert(last) @ end)
