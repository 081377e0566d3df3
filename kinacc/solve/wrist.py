"""Closed-form inverse position of wrist-partitioned 6R arms, vectorised over samples.

An arm qualifies when it is one chain of six revolute pairs from the fixed link to the
end-effector and the axes of pairs 4, 5 and 6 meet at one point W, the **wrist centre**
(FANUC-200iB, PUMA 560 and most industrial arms). Everything is derived from the
:class:`~kinacc.model.linkage.Linkage` (each pair's ``before · Z(q) · after``), so both DH conventions
and any base and tool transforms are handled alike. Pieper's decomposition:

1. W lies on axes 4, 5, 6, so it is fixed in links 3 and 6: the target pose ``T*`` gives it,
   ``W = T* · tool⁻¹ · w_6``, and pairs 1–3 alone must place it (**position subproblem**);
2. pairs 4–6 then make the remaining rotation (**orientation subproblem**).

Position subproblem. With ``Z(q)`` the rotation about the local z axis, ``M1 = A1 B2``,
``M2 = A2 B3``, ``x = B1⁻¹ W`` and ``p = A3 w_3`` (``B_i``, ``A_i`` a pair's ``before`` and
``after``)::

    x = Z(q1) · M1 · Z(q2) · M2 · Z(q3) · p

``|x|²`` and ``x_z`` do not change with q1. With ``M1 = (R, t)``, ``a = Rᵀ t``, ``b = Rᵀ e_z``,
``g = M2 Z(q3) p`` and ``r`` the first two components of ``Z(q2) g``, they give (Pieper)::

    K r = ρ(q3),   K = [a_x a_y; b_x b_y],   |r|² = g_x² + g_y²                       (P)

    ρ_1 = (|x|² − |t|² − |g|²)/2 − a_z g_z,   ρ_2 = x_z − t_z − b_z g_z,

where ``ρ``, ``|g|²`` and ``g_z`` are linear in ``(cos q3, sin q3)``.

* **K of rank 1** (axes 1 and 2 meet or are parallel): its left null vector ``u`` gives
  ``u · ρ(q3) = 0``, one equation ``A cos q3 + B sin q3 = C`` (two roots); ``r`` then lies on a
  line and on a circle (two roots); q2 and then q1 follow by ``atan2``.
* The same for the **reversed chain** ``p = Z(−q3) M2⁻¹ Z(−q2) M1⁻¹ Z(−q1) x`` when axes 2 and 3
  meet or are parallel (the common "axes 1 ⊥ 2, 2 ∥ 3" arm): it solves the shoulder q1 first,
  then the elbow.
* Otherwise ``r = K⁻¹ ρ(q3)`` and ``|r|² = g_x² + g_y²`` is a **quartic** in ``tan(q3/2)``,
  solved for all samples at once as the eigenvalues of its companion matrices.

Orientation subproblem. ``U = R_B4ᵀ R_03ᵀ R* R_E6ᵀ = Z(q4) N1 Z(q5) N2 Z(q6)`` (``N1``, ``N2``
the constant rotations between the wrist axes, ``R_E6`` that of ``A6 · tool``). With
``w = U e_z``, ``v = N2 e_z`` and ``n = N1ᵀ e_z``, the z component of ``Z(q4)ᵀ w = N1 Z(q5) v``
gives ``n · Z(q5) v = w_z``, again ``A cos q5 + B sin q5 = C`` (two roots: wrist flip / no flip);
then q4 and q6 by ``atan2``.

Up to 4 × 2 = 8 solutions per pose. Each is checked by forward kinematics and, where its pose
error exceeds :data:`POSE_TOLERANCE`, polished by Newton steps (``theory.md``'s ``J dq = log``,
the step of :func:`kinacc.solve.position.newton`, batched); a candidate that still does not reproduce
the pose is not a solution.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..core.record import frozen
from ..geometry.transform import invert
from ..model.linkage import Linkage
from .equations import Problem
from .kinematics import pair_axes
from .tolerances import POSE_ANGLE, pose_position_tolerance

#: Every solution reproduces the target orientation to this, rad, and its position to
#: :func:`~kinacc.solve.tolerances.pose_position_tolerance` of the length scale (~1e4 ulps):
#: a solution, not an approximation of one.
POSE_TOLERANCE = POSE_ANGLE
#: Newton polishing steps at most, for candidates whose pose error exceeds POSE_TOLERANCE
#: (the closed form is exact to rounding; near a singular pose it loses ~half the digits and
#: Newton, quadratic or at worst linear there, recovers them in 1–3 steps).
POLISH_STEPS = 4
#: Geometry tests of the model (axes meeting, parallel, a matrix of rank 1), relative to the
#: linkage's length scale for lengths: the model is built from exact DH numbers, so 1e-9 only
#: absorbs the rounding of the products of its transforms.
GEOMETRY_TOLERANCE = 1e-9
#: A sinusoid equation ``A cos + B sin = C`` still has its (double) root when ``|C|`` exceeds
#: ``hypot(A, B)`` by this relative amount — rounding at a tangency; the pose check decides.
TANGENCY_SLACK = 1e-10
#: Quartic roots with an imaginary part below this (relative to 1 + |root|) are taken as real
#: candidates: a double root splits by ~sqrt(eps) = 1.5e-8 into a complex pair; the pose check
#: (after polishing) rejects any candidate that is not a real solution.
ROOT_IMAGINARY = 1e-6
#: A denominator (distance of a point from an axis) below this × length scale makes the pose
#: degenerate: infinitely many solutions (e.g. the wrist centre on axis 1).
DEGENERATE = 1e-12

MAX_SOLUTIONS = 8

_EZ = np.array([0.0, 0.0, 1.0])


@frozen
class WristArm:
    """The constant geometry of a wrist-partitioned 6R arm (see the module docstring).

    Attributes
    ----------
    problem : Problem
    order : tuple of int
        File index of the pair at each place of the chain (chain order → file order).
    route : {"shoulder-first", "elbow-first", "quartic"}
        How the position subproblem is solved.
    named : bool
        Axes 2 ∥ 3 (and 1 not ∥ 2): the solutions have the names shoulder front/back, elbow
        up/down, wrist flip/no-flip (:func:`names`).
    """

    problem: Problem
    order: tuple
    route: str
    named: bool
    B1inv: np.ndarray        # (4, 4)
    M1: np.ndarray           # (4, 4) A1 B2
    M2: np.ndarray           # (4, 4) A2 B3
    p: np.ndarray            # (3,) wrist centre in the frame of pair 3 (rotating with q3)
    w3: np.ndarray           # (3,) wrist centre in link 3's frame
    w4: np.ndarray           # (3,) wrist centre in pair 4's frame
    w_end: np.ndarray        # (3,) wrist centre in the end-effector frame
    R_B1: np.ndarray         # (3, 3) rotations of the position chain, for R_03
    R_M1: np.ndarray
    R_M2: np.ndarray
    R_A3: np.ndarray
    R_B4: np.ndarray         # (3, 3) rotations of the orientation chain
    N1: np.ndarray
    N2: np.ndarray
    R_E6: np.ndarray
    rank1: tuple | None      # (u_min, u_max, s_max, v_max, scale) for the rank-1 routes
    front_reference: float   # sign that makes "front" the zero configuration's side
    length_scale: float

    @property
    def linkage(self) -> Linkage:
        return self.problem.linkage

    @property
    def position_tolerance(self) -> float:
        """Largest position error of a solution (file length unit), relative to the size."""
        return pose_position_tolerance(self.length_scale)


# --- detection ---------------------------------------------------------------------------
#: The arms :func:`detect` found lately, by Problem object (an analysis asks several times:
#: the tracking, the branch listing, the naming); the Problem is kept with its answer, so an
#: id is never taken for another object's.
_DETECTED: dict = {}


def detect(problem: Problem) -> WristArm | None:
    """The wrist-partitioned arm ``problem`` poses, or None if it is not one (see
    :func:`_detect`); remembered for the last few Problem objects."""
    known = _DETECTED.get(id(problem))
    if known is not None and known[0] is problem:
        return known[1]
    arm = _detect(problem)
    if len(_DETECTED) >= 8:
        _DETECTED.clear()
    _DETECTED[id(problem)] = (problem, arm)
    return arm


def _detect(problem: Problem) -> WristArm | None:
    """The wrist-partitioned arm ``problem`` poses, or None if it is not one.

    Qualifies: inverse analysis (end-effector pose — the full pose — prescribed, no driven pair) of a serial
    chain of six revolute pairs crossed from the fixed link outwards, whose axes 4, 5, 6 meet
    at one point, with adjacent axes of the wrist not parallel and the position subproblem not
    degenerate (the wrist centre off axis 3; axes 1, 2 not coincident).
    """
    linkage = problem.linkage
    if (linkage.is_closed or problem.known or len(problem.constraints) != 1
            or problem.constraints[0].kind != "end_effector" or problem.task != "pose"
            or len(linkage.pairs) != 6):
        return None
    path = linkage.end_effector_path
    if len(path) != 6 or any(s.sign != 1 for s in path):
        return None
    order = tuple(s.pair for s in path)
    chain = [linkage.pairs[i] for i in order]
    if any(p.kind != "R" for p in chain):
        return None
    L = linkage.length_scale
    tol = GEOMETRY_TOLERANCE

    q0 = np.zeros((1, 6))
    frames = pair_axes(linkage, q0)[0][list(order)]           # (6, 4, 4) chain order
    z, o = frames[:, :3, 2], frames[:, :3, 3]
    for i, j in ((3, 4), (4, 5)):
        if np.linalg.norm(np.cross(z[i], z[j])) < tol:
            return None
    W = _closest_point(o[3:], z[3:])
    if max(_line_distance(W, o[i], z[i]) for i in (3, 4, 5)) > tol * L:
        return None

    # frames along the chain at q = 0 (the pairs' "before"/"after" only)
    B = [p.before for p in chain]
    A = [p.after for p in chain]
    T03 = B[0] @ A[0] @ B[1] @ A[1] @ B[2] @ A[2]
    T06 = T03 @ B[3] @ A[3] @ B[4] @ A[4] @ B[5] @ A[5]
    w3 = (invert(T03) @ np.append(W, 1.0))[:3]
    w6 = (invert(T06) @ np.append(W, 1.0))[:3]
    w_end = (invert(linkage.tool) @ np.append(w6, 1.0))[:3]
    p = (A[2] @ np.append(w3, 1.0))[:3]
    M1, M2 = A[0] @ B[1], A[1] @ B[2]
    if math.hypot(p[0], p[1]) < tol * L:        # the wrist centre on axis 3: q3 does not move it
        return None

    reverse = _rank1(invert(M2), L)
    forward = _rank1(M1, L)
    if reverse is not None:
        route, rank1 = "shoulder-first", reverse
    elif forward is not None:
        route, rank1 = "elbow-first", forward
        # q3 from u·ρ(q3) = 0 needs that combination to depend on q3 (constant here)
        _, fc, fs = _elimination_coefficients(np.zeros((1, 3)), p[None, :], M1, M2, rank1)
        if math.hypot(fc[0], fs[0]) < tol * L:
            return None
    else:
        if _singular_values(M1, L)[0] < tol:   # axes 1 and 2 coincide
            return None
        route, rank1 = "quartic", None

    named = bool(np.linalg.norm(np.cross(z[1], z[2])) < tol
                 and np.linalg.norm(np.cross(z[0], z[1])) >= tol)
    arm = WristArm(problem=problem, order=order, route=route, named=named,
                   B1inv=invert(B[0]), M1=M1, M2=M2, p=p, w3=w3,
                   w4=(invert(B[3]) @ np.append(w3, 1.0))[:3], w_end=w_end,
                   R_B1=B[0][:3, :3], R_M1=M1[:3, :3], R_M2=M2[:3, :3], R_A3=A[2][:3, :3],
                   R_B4=B[3][:3, :3], N1=(A[3] @ B[4])[:3, :3], N2=(A[4] @ B[5])[:3, :3],
                   R_E6=(A[5] @ linkage.tool)[:3, :3], rank1=rank1, front_reference=1.0,
                   length_scale=L)
    if _wrist_amplitude(arm) < tol:             # axis 6 ∥ axis 4 whatever q5: not a wrist
        return None
    if named:   # "front" is the side the wrist centre is on in the zero configuration
        raw = _raw_signs(arm, np.zeros((1, 6)))[0]
        reference = raw[0] if abs(raw[0]) > tol * L else _shoulder_side(z, o)
        arm = replace(arm, front_reference=1.0 if reference >= 0 else -1.0)
    return arm


def _closest_point(points, directions):
    """The point nearest (least squares) to the lines ``points[i] + λ directions[i]``."""
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for o, d in zip(points, directions):
        P = np.eye(3) - np.outer(d, d)
        A += P
        b += P @ o
    return np.linalg.solve(A, b)


def _line_distance(x, o, d):
    return float(np.linalg.norm(np.cross(x - o, d)))


def _shoulder_side(z, o):
    """Sign of the common normal from axis 1 to axis 2 along z1 × z2 (0 if they meet)."""
    n = np.cross(z[0], z[1])
    return float(np.dot(o[1] - o[0], n))


def _singular_values(M1, L):
    R, t = M1[:3, :3], M1[:3, 3]
    K = np.array([(R.T @ t)[:2] / L, R[2, :2]])
    return np.linalg.svd(K, compute_uv=False)


def _rank1(M1, L):
    """SVD data of ``K`` (rows scaled to be dimensionless) if it has rank 1, else None."""
    R, t = M1[:3, :3], M1[:3, 3]
    K = np.array([(R.T @ t)[:2] / L, R[2, :2]])
    U, S, Vt = np.linalg.svd(K)
    if S[0] < GEOMETRY_TOLERANCE or S[1] > GEOMETRY_TOLERANCE * S[0]:
        return None
    return (U[:, 1], U[:, 0], float(S[0]), Vt[0], L)


def _wrist_amplitude(arm: WristArm) -> float:
    n, v = arm.N1.T @ _EZ, arm.N2 @ _EZ
    return math.hypot(n[0] * v[0] + n[1] * v[1], n[1] * v[0] - n[0] * v[1])


# --- the position subproblem ---------------------------------------------------------------
def _g_terms(p, M2):
    """``g(q3) = M2 Z(q3) p = G0 + Gc cos q3 + Gs sin q3``, each (N, 3)."""
    R2, t2 = M2[:3, :3], M2[:3, 3]
    px, py, pz = p[:, 0], p[:, 1], p[:, 2]
    zero = np.zeros_like(px)
    G0 = pz[:, None] * R2[:, 2] + t2
    Gc = np.stack([px, py, zero], -1) @ R2.T
    Gs = np.stack([-py, px, zero], -1) @ R2.T
    return G0, Gc, Gs


def _rho_terms(x, p, M1, M2, L):
    """``ρ_1 / L`` and ``ρ_2`` of (P) as ``e0 + ec cos q3 + es sin q3``: arrays (N, 2) each."""
    R, t = M1[:3, :3], M1[:3, 3]
    a, b = R.T @ t, R[2]
    G0, Gc, Gs = _g_terms(p, M2)
    dot = lambda u, w: np.sum(u * w, axis=-1)
    e1 = [((dot(x, x) - t @ t - dot(G0, G0) - dot(Gc, Gc)) / 2 - a[2] * G0[:, 2]) / L,
          (-dot(G0, Gc) - a[2] * Gc[:, 2]) / L,
          (-dot(G0, Gs) - a[2] * Gs[:, 2]) / L]
    e2 = [x[:, 2] - t[2] - b[2] * G0[:, 2], -b[2] * Gc[:, 2], -b[2] * Gs[:, 2]]
    return [np.stack([u, w], -1) for u, w in zip(e1, e2)], (G0, Gc, Gs)


def _elimination_coefficients(x, p, M1, M2, rank1):
    u_min = rank1[0]
    (e0, ec, es), _ = _rho_terms(x, p, M1, M2, rank1[4])
    return e0 @ u_min, ec @ u_min, es @ u_min


def solve_sinusoid(A, B, C):
    """Both roots of ``A cos θ + B sin θ = C``: ``θ = atan2(B, A) ± acos(C / hypot(A, B))``.

    Parameters
    ----------
    A, B, C : ndarray, shape (N,)

    Returns
    -------
    theta : ndarray, shape (N, 2)
        The ``+`` root first. NaN where there is no real root.
    """
    R = np.hypot(A, B)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = C / R
    ok = np.abs(ratio) <= 1.0 + TANGENCY_SLACK
    delta = np.arccos(np.clip(ratio, -1.0, 1.0))
    phi = np.arctan2(B, A)
    theta = np.stack([phi + delta, phi - delta], -1)
    return np.where(ok[:, None], theta, np.nan)


def _position_rank1(x, p, M1, M2, rank1):
    """Position subproblem when ``K`` has rank 1 (module docstring), for chain ``x = Z M1 Z M2 Z p``.

    Parameters
    ----------
    x, p : ndarray, shape (N, 3)

    Returns
    -------
    q : ndarray, shape (N, 4, 3)
        ``(q1, q2, q3)`` for the four sign choices (q3 root, then r root); NaN where none.
    degenerate : ndarray of bool, shape (N,)
    """
    u_min, u_max, s_max, v_max, L = rank1
    (e0, ec, es), (G0, Gc, Gs) = _rho_terms(x, p, M1, M2, L)
    f0, fc, fs = e0 @ u_min, ec @ u_min, es @ u_min
    degenerate = np.hypot(fc, fs) < DEGENERATE * L
    q3 = solve_sinusoid(fc, fs, -f0)                                   # (N, 2)
    c, s = np.cos(q3)[..., None], np.sin(q3)[..., None]
    g = G0[:, None] + Gc[:, None] * c + Gs[:, None] * s                 # (N, 2, 3)
    rho = e0[:, None] + ec[:, None] * c + es[:, None] * s               # (N, 2, 2)
    gamma = (rho @ u_max) / s_max
    m2 = g[..., 0] ** 2 + g[..., 1] ** 2
    disc = m2 - gamma**2
    ok = disc >= -TANGENCY_SLACK * m2
    tau = np.sqrt(np.maximum(disc, 0.0))
    tau = np.stack([tau, -tau], -1)                                     # (N, 2, 2)
    # r = γ v_max + τ v_⊥ with v_⊥ = (−v_max,y, v_max,x), by components: (N, 2, 2) each
    gamma = np.where(ok, gamma, np.nan)[..., None]
    r_x = gamma * v_max[0] - tau * v_max[1]
    r_y = gamma * v_max[1] + tau * v_max[0]
    q2 = np.arctan2(r_y, r_x) - np.arctan2(g[..., 1], g[..., 0])[..., None]
    degenerate |= np.any(m2 < (DEGENERATE * L) ** 2, axis=-1)
    q3 = np.broadcast_to(q3[..., None], q2.shape)
    g = np.broadcast_to(g[:, :, None], q2.shape + (3,))
    q1 = _first_angle(x, M1, q2, g, L)
    degenerate |= np.hypot(x[:, 0], x[:, 1]) < DEGENERATE * L
    return np.stack([q1, q2, q3], -1).reshape(x.shape[0], 4, 3), degenerate


def _first_angle(x, M1, q2, g, L):
    """``q1`` with ``x = Z(q1) f``, ``f = M1 Z(q2) g``: ``atan2(x_y, x_x) − atan2(f_y, f_x)``."""
    R, t = M1[:3, :3], M1[:3, 3]
    c, s = np.cos(q2), np.sin(q2)
    zg = (c * g[..., 0] - s * g[..., 1], s * g[..., 0] + c * g[..., 1], g[..., 2])   # Z(q2) g
    f_x, f_y = (_combine([(R[i, 0], zg[0]), (R[i, 1], zg[1]), (R[i, 2], zg[2])], c) + t[i]
                for i in (0, 1))
    xb = x.reshape((x.shape[0],) + (1,) * (q2.ndim - 1) + (3,))
    return np.arctan2(xb[..., 1], xb[..., 0]) - np.arctan2(f_y, f_x)


def _position_quartic(x, p, M1, M2, L):
    """Position subproblem for ``K`` of rank 2: ``r = K⁻¹ ρ(q3)``, ``|r|² = g_x² + g_y²``.

    The condition is a quadratic form in ``(cos q3, sin q3, 1)``; with ``q3 = θ0 + 2 atan τ``
    (θ0 per sample, chosen so that the leading coefficient is not small) it is a quartic in τ,
    whose roots are the eigenvalues of its companion matrix.

    Returns
    -------
    q : ndarray, shape (N, 4, 3)
        NaN where a root is not real.
    degenerate : ndarray of bool, shape (N,)
    """
    R, t = M1[:3, :3], M1[:3, 3]
    K = np.array([(R.T @ t)[:2] / L, R[2, :2]])
    Kinv = np.linalg.inv(K)
    (e0, ec, es), (G0, Gc, Gs) = _rho_terms(x, p, M1, M2, L)
    r0, rc, rs = e0 @ Kinv.T, ec @ Kinv.T, es @ Kinv.T                 # (N, 2)
    dot = lambda u, w: np.sum(u * w, axis=-1)
    # |r|² − |g|² + g_z² = 0 as [c s 1] Q [c s 1]ᵀ
    Q = np.empty((x.shape[0], 3, 3))
    Q[:, 0, 0] = dot(rc, rc) + Gc[:, 2] ** 2
    Q[:, 1, 1] = dot(rs, rs) + Gs[:, 2] ** 2
    Q[:, 2, 2] = dot(r0, r0) + G0[:, 2] ** 2 - dot(G0, G0) - dot(Gc, Gc)
    Q[:, 0, 1] = Q[:, 1, 0] = dot(rc, rs) + Gc[:, 2] * Gs[:, 2]
    Q[:, 0, 2] = Q[:, 2, 0] = dot(rc, r0) + Gc[:, 2] * G0[:, 2] - dot(G0, Gc)
    Q[:, 1, 2] = Q[:, 2, 1] = dot(rs, r0) + Gs[:, 2] * G0[:, 2] - dot(G0, Gs)
    best_coef, best_theta, best_quality = None, None, None
    for theta0 in (0.0, 2 * math.pi / 3, 4 * math.pi / 3):
        co, si = math.cos(theta0), math.sin(theta0)
        P = np.array([[co, -si, 0.0], [si, co, 0.0], [0.0, 0.0, 1.0]])  # (c, s, 1) = P (c', s', 1)
        Qr = P.T @ Q @ P
        qcc, qss, q11 = Qr[:, 0, 0], Qr[:, 1, 1], Qr[:, 2, 2]
        qcs, qc1, qs1 = Qr[:, 0, 1], Qr[:, 0, 2], Qr[:, 1, 2]
        coef = np.stack([qcc - 2 * qc1 + q11, 4 * (qs1 - qcs), 2 * (2 * qss - qcc + q11),
                         4 * (qcs + qs1), qcc + 2 * qc1 + q11], -1)      # τ⁴ … τ⁰
        quality = np.abs(coef[:, 0]) / np.max(np.abs(coef), axis=-1)
        if best_coef is None:
            best_coef, best_theta, best_quality = coef, np.full(len(coef), theta0), quality
        else:
            better = quality > best_quality
            best_coef = np.where(better[:, None], coef, best_coef)
            best_theta = np.where(better, theta0, best_theta)
            best_quality = np.where(better, quality, best_quality)
    degenerate = ~(best_quality > 0)
    lead = np.where(degenerate, 1.0, best_coef[:, 0])
    companion = np.zeros((x.shape[0], 4, 4))
    companion[:, 0, :] = -best_coef[:, 1:] / lead[:, None]
    companion[:, 1, 0] = companion[:, 2, 1] = companion[:, 3, 2] = 1.0
    roots = np.linalg.eigvals(companion)                                 # (N, 4)
    real = np.abs(roots.imag) <= ROOT_IMAGINARY * (1.0 + np.abs(roots))
    q3 = best_theta[:, None] + 2.0 * np.arctan(roots.real)
    q3 = np.where(real & ~degenerate[:, None], q3, np.nan)
    c, s = np.cos(q3)[..., None], np.sin(q3)[..., None]
    r = r0[:, None] + rc[:, None] * c + rs[:, None] * s                  # (N, 4, 2)
    g = G0[:, None] + Gc[:, None] * c + Gs[:, None] * s                  # (N, 4, 3)
    q2 = np.arctan2(r[..., 1], r[..., 0]) - np.arctan2(g[..., 1], g[..., 0])
    degenerate |= np.any(g[..., 0] ** 2 + g[..., 1] ** 2 < (DEGENERATE * L) ** 2, axis=-1)
    q1 = _first_angle(x, M1, q2, g, L)
    degenerate |= np.hypot(x[:, 0], x[:, 1]) < DEGENERATE * L
    return np.stack([q1, q2, q3], -1), degenerate


def position_solutions(arm: WristArm, W):
    """All ``(q1, q2, q3)`` placing the wrist centre at ``W``.

    Parameters
    ----------
    W : ndarray, shape (N, 3)
        Wrist centre, ground frame.

    Returns
    -------
    q : ndarray, shape (N, 4, 3)
        NaN rows where there are fewer than four.
    degenerate : ndarray of bool, shape (N,)
        Poses with infinitely many solutions (e.g. the wrist centre on axis 1).
    """
    x = W @ arm.B1inv[:3, :3].T + arm.B1inv[:3, 3]
    p = np.broadcast_to(arm.p, x.shape)
    if arm.route == "shoulder-first":
        qr, degenerate = _position_rank1(p, x, invert(arm.M2), invert(arm.M1), arm.rank1)
        q = -qr[..., ::-1]
    elif arm.route == "elbow-first":
        q, degenerate = _position_rank1(x, p, arm.M1, arm.M2, arm.rank1)
    else:
        q, degenerate = _position_quartic(x, p, arm.M1, arm.M2, arm.length_scale)
    return q, degenerate


# --- the orientation subproblem ------------------------------------------------------------
# Vectors are handled as their three component arrays (structure of arrays): a product of a
# stack of 1 × 3 rows by a constant 3 × 3 matrix is then nine multiply-adds over contiguous
# arrays, ~5× faster in numpy than a stacked matmul or broadcasting over a trailing axis of 3,
# and terms whose constant coefficient is 0 or ±1 (most of a DH chain's) cost nothing.
def _combine(terms, like):
    """``Σ coef · array`` skipping zero coefficients; ``like`` gives the shape if all are."""
    out = None
    for coef, array in terms:
        if coef == 0.0:
            continue
        term = array if coef == 1.0 else (-array if coef == -1.0 else coef * array)
        out = term if out is None else out + term
    return np.zeros(np.shape(like)) if out is None else out


def _row_z(r, c, s):
    """The row vector ``r`` (components) times ``Z(q)``, with ``c, s = cos q, sin q``."""
    return (c * r[0] + s * r[1], c * r[1] - s * r[0], r[2])


def _row_c(r, C):
    """The row vector ``r`` (components) times the constant 3 × 3 ``C``."""
    return tuple(_combine([(C[0, j], r[0]), (C[1, j], r[1]), (C[2, j], r[2])], r[0])
                 for j in range(3))


def orientation_solutions(arm: WristArm, q123, R_target):
    """``(q4, q5, q6)`` for each position solution (module docstring).

    Only two columns of ``U`` are needed, ``u = U e_x`` and ``w = U e_z``; they are the rows 0
    and 2 of ``Uᵀ = R_E6 R*ᵀ R_B1 Z(q1) R_M1 Z(q2) R_M2 Z(q3) R_A3 R_B4``. Then q6 from the
    row ``(Z(q4) N1 e_z)ᵀ U = (N2ᵀ e_z)ᵀ Z(q6)`` (comment below).

    Parameters
    ----------
    q123 : ndarray, shape (N, 4, 3)
    R_target : ndarray, shape (N, 3, 3)
        End-effector orientation, ground frame.

    Returns
    -------
    q : ndarray, shape (N, 4, 2, 3)
        The ``+`` root of q5 first; NaN where none.
    """
    # uᵀ = e_xᵀ R_E6 R*ᵀ R_B1 = (R* R_E6ᵀ e_x)ᵀ R_B1, wᵀ likewise with e_z: BLAS products
    # of all samples' rows at once
    N = R_target.shape[0]
    target_rows = np.ascontiguousarray(R_target).reshape(-1, 3)
    u, w = ((target_rows @ arm.R_E6[i]).reshape(N, 3) @ arm.R_B1 for i in (0, 2))
    u, w = tuple(u[:, j, None] for j in range(3)), tuple(w[:, j, None] for j in range(3))
    for k, C in enumerate((arm.R_M1, arm.R_M2, arm.R_A3 @ arm.R_B4)):
        c, s = np.cos(q123[..., k]), np.sin(q123[..., k])                      # (N, 4)
        u, w = _row_c(_row_z(u, c, s), C), _row_c(_row_z(w, c, s), C)
    n, v = arm.N1.T @ _EZ, arm.N2 @ _EZ
    A = n[0] * v[0] + n[1] * v[1]
    B = n[1] * v[0] - n[0] * v[1]
    C = w[2] - n[2] * v[2]
    q5 = solve_sinusoid(np.full(C.size, A), np.full(C.size, B),
                        C.reshape(-1)).reshape(C.shape + (2,))               # (N, 4, 2)
    c5, s5 = np.cos(q5), np.sin(q5)
    Z5v = (c5 * v[0] - s5 * v[1], s5 * v[0] + c5 * v[1], np.full(q5.shape, v[2]))
    h = _row_c(Z5v, arm.N1.T)                                                 # N1 Z(q5) v
    q4 = np.arctan2(w[1], w[0])[..., None] - np.arctan2(h[1], h[0])
    # q6: with n1 = N1 e_z (axis 5 after pair 4), n1ᵀ Z(q4)ᵀ U = e_zᵀ N2 Z(q6) = mᵀ Z(q6),
    # m = N2ᵀ e_z; the row ℓ = (Z(q4) n1)ᵀ U has ℓ_x = (Z(q4) n1)·u, ℓ_y = (Z(q4) n1)·(w × u)
    # and (ℓ_x, ℓ_y) = (m_x c6 + m_y s6, m_y c6 − m_x s6) — a rotation of (m_x, m_y) by −q6.
    n1, m = arm.N1 @ _EZ, arm.N2.T @ _EZ
    c4, s4 = np.cos(q4), np.sin(q4)
    a = (c4 * n1[0] - s4 * n1[1], s4 * n1[0] + c4 * n1[1], n1[2])           # Z(q4) n1
    y = (w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0])
    lx = sum(a[i] * u[i][..., None] for i in range(3))
    ly = sum(a[i] * y[i][..., None] for i in range(3))
    q6 = np.arctan2(m[1] * lx - m[0] * ly, m[0] * lx + m[1] * ly)
    return np.stack([q4, q5, q6], -1)


# --- all solutions, checked and polished -----------------------------------------------------
def wrap_angles(q):
    """Angles into (−π, π] (NaN stays NaN)."""
    return q - 2 * math.pi * np.ceil((q - math.pi) / (2 * math.pi))


def candidates(arm: WristArm, pose):
    """Closed-form candidates, not yet checked: shape (N, 8, 6) in file order (all-NaN rows
    where a root is not real), and the degenerate-pose mask (N,). Slot ``2 k + w``: position
    root k, wrist root w."""
    pose = np.asarray(pose, dtype=float)
    q123, degenerate = position_solutions(arm, wrist_centre(arm, pose))
    return assemble(arm, q123, orientation_solutions(arm, q123, pose[:, :3, :3])), degenerate


def wrist_centre(arm: WristArm, pose):
    """``W = T* · tool⁻¹ · w_6`` of poses (N, 4, 4), shape (N, 3)."""
    return np.einsum("nij,j->ni", pose[:, :3, :3], arm.w_end) + pose[:, :3, 3]


def assemble(arm: WristArm, q123, q456):
    """Whole solutions from position roots (N, K, 3) and their wrist roots (N, K, 2, 3):
    shape (N, 2K, 6) in file order, angles in (−π, π], a row all NaN where any part is."""
    N, K = q123.shape[:2]
    chain = np.concatenate([np.broadcast_to(q123[:, :, None], (N, K, 2, 3)), q456], -1)
    chain = chain.reshape(N, 2 * K, 6)
    if arm.order == tuple(range(6)):
        q = chain
    else:
        q = np.empty_like(chain)
        q[..., list(arm.order)] = chain
    q[~np.all(np.isfinite(q), axis=-1)] = np.nan        # a slot is a whole solution or none
    return wrap_angles(q)


def _chain(arm: WristArm, q, frames: bool = False):
    """Forward kinematics in components: ``B1 Z(q1) (A1 B2) Z(q2) … Z(q6) (A6 · tool)``.

    Returns the end-effector rotation ``R[i][j]`` and origin ``p[i]`` (arrays (M,)), and with
    ``frames`` the axis direction ``z`` and point ``o`` of every pair (lists of 3 arrays).
    """
    linkage = arm.linkage
    chain = [linkage.pairs[i] for i in arm.order]
    M = q.shape[0]
    first = chain[0].before
    R = [[np.full(M, first[i, j]) for j in range(3)] for i in range(3)]
    p = [np.full(M, first[i, 3]) for i in range(3)]
    axes = []
    for k, index in enumerate(arm.order):
        if frames:
            axes.append(([R[0][2], R[1][2], R[2][2]], list(p)))
        following = chain[k + 1].before if k + 1 < len(chain) else linkage.tool
        C = chain[k].after @ following
        c, s = np.cos(q[:, index]), np.sin(q[:, index])
        rows = [_row_z(R[i], c, s) for i in range(3)]
        R = [[_combine([(C[0, j], r[0]), (C[1, j], r[1]), (C[2, j], r[2])], c) for j in range(3)]
             for r in rows]
        p = [_combine([(C[0, 3], r[0]), (C[1, 3], r[1]), (C[2, 3], r[2])], c) + p[i]
             for i, r in enumerate(rows)]
    return (R, p, axes) if frames else (R, p)


def forward(arm: WristArm, q):
    """End-effector pose, shape (M, 3, 4) (the last row of the 4 × 4 omitted), of
    configurations ``q`` (M, 6) in file order."""
    R, p = _chain(arm, np.asarray(q, dtype=float))
    return np.stack([np.stack(R[i] + [p[i]], -1) for i in range(3)], -2)


def pose_errors(arm: WristArm, q, pose, chain=None):
    """Position error (file length unit) and rotation error (rad) of configurations.

    Parameters
    ----------
    q : ndarray, shape (M, 6)
    pose : ndarray, shape (M, 4, 4)
    chain : tuple, optional
        ``_chain(arm, q, frames=True)`` if already computed.

    Returns
    -------
    position, rotation : ndarray, shape (M,)
        ``|p(q) − p*|`` and the rotation angle of ``R*ᵀ R(q)``, from
        ``‖R − R*‖_F = 2√2 sin(θ/2)`` (exact for 0 ≤ θ ≤ π).
    """
    R, p = _chain(arm, q)[:2] if chain is None else chain[:2]
    position = np.sqrt(sum((p[i] - pose[:, i, 3]) ** 2 for i in range(3)))
    chord = np.sqrt(sum((R[i][j] - pose[:, i, j]) ** 2 for i in range(3) for j in range(3)))
    rotation = 2.0 * np.arcsin(np.minimum(chord / (2.0 * math.sqrt(2.0)), 1.0))
    return position, rotation


def _polish(arm: WristArm, q, pose):
    """One Newton step ``J dq = log(T* T(q)⁻¹)`` per row (:func:`kinacc.solve.position.newton`)."""
    from .kinematics import pair_screws
    from .position import Prescribed, closure_error

    problem = arm.problem
    M = q.shape[0]
    target = Prescribed(np.zeros(M), pose, np.zeros((M, 6)), np.zeros((M, 6)),
                        np.zeros((M, 0)), np.zeros((M, 0)), np.zeros((M, 0)))
    rw = problem.row_weights()
    error = closure_error(problem, q, target) * rw
    J = problem.jacobian(pair_screws(problem.linkage, pair_axes(problem.linkage, q))) * rw[:, None]
    ok = np.abs(np.linalg.det(J)) > 1e-300
    dq = np.zeros_like(q)
    if np.any(ok):
        dq[ok] = np.linalg.solve(J[ok], error[ok][..., None])[..., 0]
    return q + dq


def solve(arm: WristArm, pose, tolerance: float = POSE_TOLERANCE):
    """Every real inverse solution of the poses ``pose``, checked to ``tolerance``.

    Parameters
    ----------
    pose : ndarray, shape (N, 4, 4)
        End-effector poses, ground frame.

    Returns
    -------
    q : ndarray, shape (N, 8, 6)
        Pair variables in file order, angles in (−π, π]; rows that are not solutions are NaN.
    valid : ndarray of bool, shape (N, 8)
        Which rows are solutions (they reproduce the pose to ``tolerance``, mm and rad).
    degenerate : ndarray of bool, shape (N,)
        Poses with infinitely many solutions (singular: e.g. the wrist centre on axis 1).
    """
    pose = np.asarray(pose, dtype=float)
    N = pose.shape[0]
    q, degenerate = candidates(arm, pose)
    flat = q.reshape(-1, 6)
    poses = np.repeat(pose, MAX_SOLUTIONS, axis=0)
    finite = np.all(np.isfinite(flat), axis=-1)
    good = np.zeros(flat.shape[0], dtype=bool)
    todo = np.flatnonzero(finite)
    for step in range(POLISH_STEPS + 1):
        if todo.size == 0:
            break
        position, rotation = pose_errors(arm, flat[todo], poses[todo])
        ok = (position <= tolerance * (arm.position_tolerance / POSE_ANGLE)) & (rotation <= tolerance)
        good[todo[ok]] = True
        todo = todo[~ok]
        if step == POLISH_STEPS or todo.size == 0:
            break
        flat[todo] = wrap_angles(_polish(arm, flat[todo], poses[todo]))
    flat[~good] = np.nan
    return flat.reshape(N, MAX_SOLUTIONS, 6), good.reshape(N, MAX_SOLUTIONS), degenerate


# --- configuration signs and names ---------------------------------------------------------
#: The names of the three binary choices, in the order of :func:`names`.
SHOULDER = ("front", "back")
ELBOW = ("up", "down")
WRIST = ("no-flip", "flip")


def _raw_signs(arm: WristArm, q, chain=None):
    """Signed singularity functions, each changing sign only where two branches meet.

    For the named kind (axes 2 ∥ 3), columns ``(shoulder, elbow, wrist, elbow reference)``:

    * shoulder ``(W − o1) · (z1 × z2)`` — zero when the wrist centre is on the plane through
      axis 1 parallel to axis 2 (shoulder singularity);
    * elbow ``z2 · ((W − o2) × (o3 − o2))`` — zero when axes 2, 3 and W are coplanar (arm
      stretched or folded, elbow singularity);
    * wrist ``z5 · (z4 × z6)`` — zero when the wrist axes are coplanar (wrist singularity);
    * elbow reference ``z2 · ((W − o2) × z1)``: the elbow is "up" when it has the elbow's sign.

    Otherwise ``(arm, wrist)``, the arm's being ``det[z_i × (W − o_i)]_{i=1..3}``.

    Parameters
    ----------
    q : ndarray, shape (M, 6)

    Returns
    -------
    signs : ndarray, shape (M, 4) or (M, 2)
    """
    z, o, W = _axes(arm, q, chain)
    wrist = _triple(z[4], z[3], z[5])
    if arm.named:
        minus = lambda a, b: tuple(x - y for x, y in zip(a, b))
        shoulder = _triple(minus(W, o[0]), z[0], z[1]) * arm.front_reference
        elbow = _triple(z[1], minus(W, o[1]), minus(o[2], o[1]))
        reference = _triple(z[1], minus(W, o[1]), z[0])
        return np.stack([shoulder, elbow, wrist, reference], -1)
    zs, os_ = (np.stack([np.stack(v, -1) for v in vectors[:3]], 1) for vectors in (z, o))
    columns = np.cross(zs, np.stack(W, -1)[:, None, :] - os_)
    return np.stack([np.linalg.det(columns), wrist], -1)


def _triple(a, b, c):
    """``a · (b × c)`` sample by sample, vectors given by their components (3 arrays)."""
    return (a[0] * (b[1] * c[2] - b[2] * c[1])
            + a[1] * (b[2] * c[0] - b[0] * c[2])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))


def _axes(arm: WristArm, q, chain=None):
    """Axis directions ``z`` and points ``o`` of the pairs in chain order and the wrist centre
    ``W``, ground frame (from :func:`_chain`): z and o lists of six vectors, each vector and W
    its three component arrays (M,)."""
    _, _, axes = _chain(arm, q, frames=True) if chain is None else chain
    z = [tuple(zk) for zk, _ in axes]
    o = [tuple(ok) for _, ok in axes]
    d = arm.w4[2]                              # on axis 4: w4 = (0, 0, d) in pair 4's frame
    W = tuple(o[3][i] + d * z[3][i] for i in range(3))
    return z, o, W


def singularity_functions(arm: WristArm, q, chain=None):
    """The functions whose sign changes mark a crossing between branches, shape (M, k), and
    their names (:func:`_raw_signs`, without the naming reference)."""
    raw = _raw_signs(arm, q, chain)
    if arm.named:
        return raw[:, :3], ("shoulder", "elbow", "wrist")
    return raw, ("arm", "wrist")


def names(arm: WristArm, q):
    """Geometric names of configurations, ``shoulder/elbow/wrist`` (README, "Branches").

    * shoulder **front**/back: the wrist centre is on the same side of the plane through axis 1
      parallel to axis 2 as in the zero configuration (all pair variables 0) — or back;
    * elbow **up**/down: the elbow (axis 3) is on the side of the line from the shoulder
      (axis 2) to the wrist centre that axis 1 points to;
    * wrist **no-flip**/flip: ``z5 · (z4 × z6) > 0`` — turning axis 4 onto axis 6 about axis 5
      is a positive rotation below π.

    Parameters
    ----------
    q : ndarray, shape (M, 6)

    Returns
    -------
    list of str or None
        None for every row if the arm is not of the named kind, or for rows whose choices are
        undecided (exactly on a singular or a naming boundary).
    """
    if not arm.named:
        return [None] * q.shape[0]
    raw = _raw_signs(arm, q)
    out = []
    for shoulder, elbow, wrist, reference in raw:
        if shoulder == 0 or elbow * reference == 0 or wrist == 0:
            out.append(None)
            continue
        out.append(f"{SHOULDER[int(shoulder < 0)]}/{ELBOW[int(elbow * reference < 0)]}/"
                   f"{WRIST[int(wrist < 0)]}")
    return out


NAME_ORDER = [f"{s}/{e}/{w}" for s in SHOULDER for e in ELBOW for w in WRIST]


# --- the hook for kinacc.solve.branch --------------------------------------------------------------
def closed_form(problem, prescribed):
    """closed form for a wrist-partitioned 6R arm: every real solution

    Returns None when the problem is not of this kind (:data:`kinacc.solve.branch.CLOSED_FORMS`).
    """
    arm = detect(problem)
    if arm is None or prescribed.pose is None:
        return None
    from ..core.errors import AnalysisError
    from .solution import DISTINCT, Solution, distance

    q, valid, degenerate = solve(arm, prescribed.pose[:1])
    if degenerate[0]:
        raise AnalysisError("singular pose: infinitely many inverse solutions (the wrist centre "
                            "is on axis 1, or on axis 2 or 3)", t=float(prescribed.t[0]))
    rows = [q[0, k] for k in range(MAX_SOLUTIONS) if valid[0, k]]
    kept = []
    for row in rows:
        if all(distance(problem, row, other) > DISTINCT for other in kept):
            kept.append(row)
    if not kept:
        return []
    Q = np.array(kept)
    labels = names(arm, Q)
    if any(label is None for label in labels) or len(set(labels)) != len(labels):
        labels = [None] * len(kept)
    conditions = conditions_of(problem, Q)
    solutions = [Solution(Q[k], labels[k], float(conditions[k])) for k in range(len(kept))]
    if labels[0] is not None:
        solutions.sort(key=lambda s: NAME_ORDER.index(s.name))
    else:
        solutions.sort(key=lambda s: tuple(np.round(s.q, 6)))
    return solutions


def conditions_of(problem: Problem, q):
    """cond(J) of the weighted rate equations at configurations ``q`` (M, 6), shape (M,)."""
    from .kinematics import pair_screws

    return problem.conditions(pair_screws(problem.linkage, pair_axes(problem.linkage, q)))
