"""Batched Newton continuation: the branch followed at every sample at once, for linkages
without a closed form (closed loops, serial arms that are not wrist-partitioned).

It computes the path of the per-sample continuation (:func:`kinacc.solve.position.follow`):
at sample k, Newton on ``J_u dq_u = log(T* · T(q)⁻¹)`` (``theory.md``; the module docstring of
:mod:`kinacc.solve.position`) started from the previous sample advanced by its velocity,
``p_k = q_{k−1} + q̇_{k−1} (t_k − t_{k−1})``, and accepted when it converges (weighted residual
below ``Tolerances.position``), stays within ``Tolerances.max_step`` of ``p_k`` and is regular
(cond₂ of the weighted ``J_u`` at most ``Tolerances.condition``). Here the samples do not wait
for each other:

1. **coarse pass** — every :data:`STRIDE`-th sample (closer where the motion is fast), in
   windows that grow while they succeed: each window is predicted by the cubic Hermite curve
   through the last two solved samples (extrapolated), solved by Newton over all its samples as
   stacked arrays, and accepted up to its first sample that does not converge, is singular or
   lands far from its prediction;
2. **fill** — every sample between two coarse ones predicted by the cubic Hermite interpolant
   of their positions and rates (error ~ h⁴ q⁗ / 384 for a coarse step h: Newton then needs one
   or two iterations), and Newton over all samples at once;
3. **acceptance at every sample** — the per-sample criteria on the fine steps: residual, jump
   from ``p_k`` (``p_k`` from the batched ``q_{k−1}`` and its rates), and condition (a cheap
   bound, exact cond₂ only near the limit, :class:`LeastSquares`); a jump above :data:`GUARD`
   is not trusted either (a poor linear predictor may lead the per-sample Newton elsewhere);
4. **fallback** — from the first sample not accepted, the per-sample
   :func:`~kinacc.solve.position.advance` (with its sub-stepping) takes over, sample by
   sample, until its solution meets the batched one again (then the batched acceptance goes
   on) or :data:`RESUME` samples later the batched continuation restarts from there.

So every failure the per-sample path reports — a singular configuration, an input beyond the
linkage's range of motion, Newton not converging, the solution jumping between branches — is
raised by the per-sample code itself, with its message, at its instant; the batched stages only
decide where it must run.

The Newton error uses the tree's link poses only: a loop closed by chord pair c (parent P,
child C) has ``T_start · W = T_C' · T_C⁻¹ · T_start`` with ``T_C' = T_P · parent2child_c(q_c)``
(the walk's other steps are tree steps), so ``log(T* · T(q)⁻¹) = log(T_C · T_C'⁻¹)`` — the same
function as :func:`kinacc.solve.position.closure_error`, with the poses as structures of arrays
(:func:`kinacc.solve.kinematics.tree_frames`).
"""

from __future__ import annotations

import math

import numpy as np

from .equations import Problem, _svd_condition, task_rows
from .kinematics import _times_constant, screws_of_frames, tree_frames
from .normal import Cholesky
from .position import Prescribed, advance, rates_at, task_error
from .tolerances import DEFAULT, Tolerances

#: Coarse pass: at most every STRIDE-th sample.
STRIDE = 8
#: Coarse windows: the first one's samples, and the largest.
FIRST_WINDOW = 4
MAX_WINDOW = 1024
#: Newton iterations per batched solve (the coarse windows start farther away).
COARSE_ITERATIONS = 12
FILL_ITERATIONS = 8
#: A batched sample farther than this (weighted) from the per-sample predictor ``p_k`` is
#: handed to the per-sample path: there its Newton might converge elsewhere.
GUARD = 0.03
#: Per-sample and batched solutions this close (weighted) are the same root (both converged to
#: a residual below 1e-12).
ALIGN = 1e-8
#: Per-sample steps without meeting the batched path before it restarts.
RESUME = 2 * STRIDE
#: The shortest batched segment after a restart.
MIN_SPAN = 256
#: Above this bound of cond₂ (:class:`LeastSquares`), the exact cond₂ is computed (SVD).
EXACT_BOUND = 1e6


def batchable(problem: Problem) -> bool:
    """Whether the batched path applies: some unknown pair, and no more unknowns than
    equations (the mobility check has made ``J_u`` of full column rank)."""
    return 0 < len(problem.unknown) <= problem.n_rows


def take(prescribed: Prescribed, index) -> Prescribed:
    """The rows ``index`` (a slice or an index array) of ``prescribed``."""
    return prescribed.rows(index)


# --- the error and the Jacobian of every sample ---------------------------------------------------
def _log(R, p):
    """``log`` of the transforms ``(R, p)`` (structures of arrays), as in
    :func:`kinacc.geometry.transform.log_transform`: ``ω = θ s`` from the axial vector
    ``2 sin θ s`` and ``θ = atan2(sin θ, cos θ)``; ``v = G⁻¹ p``,
    ``G⁻¹ = I − [ω]/2 + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [ω]²`` (series below θ = 1e-4).
    Within 1e-6 of θ = π the axial vector has lost its digits: NaN there (the sample is far
    from closing; the per-sample path decides it). Returns a list of six arrays."""
    a = [R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]]
    sin_t = 0.5 * np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    cos_t = 0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0)
    theta = np.arctan2(sin_t, cos_t)
    small = theta < 1e-4
    t2 = theta * theta
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(small, 0.5 + t2 / 12.0, theta / (2.0 * sin_t))
        half = 0.5 * theta
        coef = np.where(small, 1.0 / 12.0 + t2 / 720.0, (1.0 - half / np.tan(half)) / t2)
    factor = np.where(theta > math.pi - 1e-6, np.nan, factor)
    w = [factor * x for x in a]
    wp = [w[1] * p[2] - w[2] * p[1], w[2] * p[0] - w[0] * p[2], w[0] * p[1] - w[1] * p[0]]
    wwp = [w[1] * wp[2] - w[2] * wp[1], w[2] * wp[0] - w[0] * wp[2], w[0] * wp[1] - w[1] * wp[0]]
    return w + [p[i] - 0.5 * wp[i] + coef * wwp[i] for i in range(3)]


def _mismatch(target, reached):
    """``target · reached⁻¹`` of two poses (R, p) as structures of arrays."""
    Rt, pt = target
    Rr, pr = reached
    R = [[Rt[i][0] * Rr[j][0] + Rt[i][1] * Rr[j][1] + Rt[i][2] * Rr[j][2] for j in range(3)]
         for i in range(3)]
    p = [pt[i] - (R[i][0] * pr[0] + R[i][1] * pr[1] + R[i][2] * pr[2]) for i in range(3)]
    return R, p


def closure(problem: Problem, q, pose=None):
    """The weighted closure error and the pair screws at configurations ``q`` (module
    docstring: the loops' errors from the chords).

    Parameters
    ----------
    q : ndarray, shape (N, n)
    pose : ndarray, shape (N, 4, 4), optional
        The prescribed end-effector pose (inverse analysis).

    Returns
    -------
    error : ndarray, shape (N, 6m)
        ``log(T* · T(q)⁻¹)`` of every constraint, rows weighted (:meth:`Problem.row_weights`);
        a partial task's rows ``(z* − z ; p* − p)`` (:func:`kinacc.solve.position.task_error`).
    screws : ndarray, shape (N, n, 6)
    tool : ndarray, shape (N, 4, 4) or None
        The tool frame reached, for a partial task's rows (:meth:`Problem.task_frame`).
    """
    linkage = problem.linkage
    N = q.shape[0]
    poses, frames = tree_frames(linkage, q)
    error = np.empty((N, problem.n_rows))
    chords = iter(linkage.chords)
    tool = None
    for row, c in enumerate(problem.constraints):
        if c.kind == "end_effector":
            reached = _times_constant(poses[linkage.end_effector], linkage.tool)
            if c.task != "pose":
                R, p = reached
                tool = np.zeros((N, 4, 4))
                for i in range(3):
                    for j in range(3):
                        tool[:, i, j] = R[i][j]
                    tool[:, i, 3] = p[i]
                tool[:, 3, 3] = 1.0
                error[:, 6 * row:6 * row + 6] = task_error(c.task, pose, tool)
                continue
            target = ([[pose[:, i, j] for j in range(3)] for i in range(3)],
                      [pose[:, i, 3] for i in range(3)])
        else:
            chord = next(chords)
            pair, frame = linkage.pairs[chord], frames[chord]
            reached = frame if pair.after_is_identity else _times_constant(frame, pair.after)
            target = poses[pair.child]
        for i, x in enumerate(_log(*_mismatch(target, reached))):
            error[:, 6 * row + i] = x
    return error * problem.row_weights(), screws_of_frames(linkage, frames, N), tool


class LeastSquares:
    """``A x = b`` in the least-squares sense for a stack of weighted ``J_u`` (N, r, u) of full
    column rank, by the normal equations (:class:`kinacc.solve.normal.Cholesky`: vectorised
    over the stack, an order of magnitude faster than LAPACK's per-matrix calls). Accurate to
    ~ε cond₂² — ample for Newton steps, predictors and the jump check (the reported rates come
    from :class:`kinacc.solve.equations.RateSystem`); cond₂ is judged by the factor's bound κ
    (cond₂ ≤ κ ≤ u cond₂), and by SVD where κ exceeds :data:`EXACT_BOUND`.
    """

    def __init__(self, A):
        self.A = A
        M = np.swapaxes(A, -1, -2) @ A
        finite = np.isfinite(M).all(axis=(1, 2))
        if not finite.all():
            M[~finite] = np.eye(A.shape[-1])
        self.factor = Cholesky(M)
        self.factor.failed |= ~finite

    def solve(self, b):
        """``x`` for right-hand sides ``b`` (N, r); NaN where the factorisation failed."""
        x = self.factor.solve(np.einsum("nji,nj->ni", self.A, b))
        x[self.factor.failed] = np.nan
        return x

    def regular(self, limit):
        """Samples whose cond₂ is at most ``limit``, shape (N,) bool: by the bound, and
        exactly (SVD) where the bound exceeds ``min(limit, EXACT_BOUND)``."""
        ok = self.factor.bound() <= min(limit, EXACT_BOUND)
        check = np.flatnonzero(~ok & np.isfinite(self.A).all(axis=(1, 2)))
        if check.size:
            ok[check] = _svd_condition(self.A[check]) <= limit
        return ok


def weighted_jacobian(problem: Problem, screws, tool=None):
    """The weighted ``J_u`` (:meth:`Problem.weighted_unknown` of :meth:`Problem.jacobian`)
    straight from the pair screws, shape (N, 6m, n_u): constraint c's block of column k is
    ``σ_c(k) $_k`` (``theory.md``), rows and columns weighted (a partial task's block from
    the tool frames ``tool``: :func:`kinacc.solve.equations.task_rows`). Written as its
    transpose, one contiguous product per constraint, where the general route moves strided
    views (several times slower on stacks of thousands)."""
    u = list(problem.unknown)
    n = len(problem.linkage.pairs)
    cw = problem.column_weights()[u]
    rw = problem.row_weights()[:6]
    S = screws[:, u, :]
    At = np.empty((len(screws), len(u), problem.n_rows))
    for row, c in enumerate(problem.constraints):
        if c.kind == "end_effector" and c.task != "pose":
            block = np.swapaxes(S * (c.signs(n)[u] * cw)[:, None], -1, -2)      # (N, 6, u)
            At[:, :, 6 * row:6 * row + 6] = np.swapaxes(task_rows(c.task, tool, block), -1, -2) * rw
            continue
        coef = (c.signs(n)[u] * cw)[:, None] * rw[None, :]
        np.multiply(S, coef, out=At[:, :, 6 * row:6 * row + 6])
    return np.swapaxes(At, -1, -2)


def driven_terms(problem: Problem, screws, rates, tool=None):
    """``J_in ω_in`` (or ``J_in α_in``), unweighted, shape (N, 6m): the driven pairs' part of
    the velocity (acceleration) equations, moved to the right-hand side."""
    known = list(problem.known)
    n = len(problem.linkage.pairs)
    out = np.empty((len(screws), problem.n_rows))
    S = screws[:, known, :]
    for row, c in enumerate(problem.constraints):
        block = np.einsum("nki,nk->ni", S, rates * c.signs(n)[known])
        if c.kind == "end_effector" and c.task != "pose":
            block = task_rows(c.task, tool, block)
        out[:, 6 * row:6 * row + 6] = block
    return out


def _system(problem: Problem, screws, tool=None):
    return LeastSquares(weighted_jacobian(problem, screws, tool))


def newton(problem: Problem, Q, prescribed: Prescribed, tol: Tolerances = DEFAULT,
           iterations: int = FILL_ITERATIONS):
    """Newton (:mod:`kinacc.solve.position`) at every sample at once, from ``Q`` (N, n); a
    sample stops iterating once its weighted residual is below ``tol.position``.

    Returns
    -------
    Q : ndarray, shape (N, n)
    converged : ndarray, shape (N,) bool
    screws : ndarray, shape (N, n, 6)
        At the returned configurations.
    tool : ndarray, shape (N, 4, 4) or None
        The tool frames there, for a partial task (:func:`closure`); None otherwise.
    """
    u = np.array(problem.unknown)
    known = list(problem.known)
    cw = problem.column_weights()[u]
    Q = np.array(Q, dtype=float)
    if known:
        Q[:, known] = prescribed.q
    N = len(Q)
    residual = np.full(N, np.inf)
    screws = np.empty((N, Q.shape[1], 6))
    tools = np.empty((N, 4, 4)) if problem.partial else None
    active = np.arange(N)
    for iteration in range(iterations + 1):
        pose = None if prescribed.pose is None else prescribed.pose[active]
        with np.errstate(all="ignore"):
            error, here, tool = closure(problem, Q[active], pose)
            res = np.sqrt(np.einsum("ni,ni->n", error, error))
        residual[active] = res
        stop = (res < tol.position) | ~np.isfinite(res) | (iteration == iterations)
        screws[active[stop]] = here[stop]
        if tools is not None:
            tools[active[stop]] = tool[stop]
        go = ~stop
        if not go.any():
            break
        active = active[go]
        system = _system(problem, here[go], None if tool is None else tool[go])
        with np.errstate(all="ignore"):
            step = system.solve(error[go]) * cw
        if len(u) == Q.shape[1]:
            Q[active] += step
        else:
            Q[active[:, None], u] += step
    return Q, residual < tol.position, screws, tools


def velocities(problem: Problem, screws, prescribed: Prescribed, tol: Tolerances = DEFAULT,
               tool=None):
    """Pair rates at solved configurations (``J_u q̇_u = V − J_in q̇_in``, ``theory.md``; the
    tool frames ``tool`` for a partial task's rows) and which samples are regular
    (cond₂ ≤ ``tol.condition``).

    Returns
    -------
    qd : ndarray, shape (N, n)
    regular : ndarray, shape (N,) bool
    """
    known, unknown = list(problem.known), list(problem.unknown)
    system = _system(problem, screws, tool)
    rhs = prescribed.V
    if known:
        rhs = rhs - driven_terms(problem, screws, prescribed.qd, tool)
    qd = np.zeros((len(screws), len(problem.linkage.pairs)))
    with np.errstate(all="ignore"):
        qd[:, unknown] = system.solve(rhs * problem.row_weights()) * problem.column_weights()[unknown]
    if known:
        qd[:, known] = prescribed.qd
    return qd, system.regular(tol.condition)


def hermite(t0, q0, v0, t1, q1, v1, t):
    """Cubic Hermite curve through ``(t0, q0, v0)`` and ``(t1, q1, v1)`` at instants ``t``
    (rows: one interval each; also beyond it, extrapolating): with ``h = t1 − t0`` and
    ``s = (t − t0)/h``, ``q = h00 q0 + h10 h v0 + h01 q1 + h11 h v1``, ``h00 = 2s³ − 3s² + 1``,
    ``h10 = s³ − 2s² + s``, ``h01 = −2s³ + 3s²``, ``h11 = s³ − s²``."""
    h = (t1 - t0)[:, None]
    s = (t - t0)[:, None] / h
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * q0 + (s3 - 2 * s2 + s) * h * v0
            + (3 * s2 - 2 * s3) * q1 + (s3 - s2) * h * v1)


def _jumps(problem, t, Q, qd, t_prev, q_prev, qd_prev):
    """``max |q_k − p_k|`` weighted (:func:`kinacc.solve.position.advance`'s jump) of the
    rows of ``Q`` at ``t``, each from the row before (the first from ``q_prev``)."""
    before_q = np.concatenate([q_prev[None], Q[:-1]])
    before_qd = np.concatenate([qd_prev[None], qd[:-1]])
    dt = np.diff(np.concatenate([[t_prev], t]))
    jump = np.abs(Q - (before_q + before_qd * dt[:, None])) / problem.column_weights()
    jump = jump.max(axis=1)
    return np.where(np.isfinite(jump), jump, np.inf)


def _leading(flags) -> int:
    """How many of ``flags`` are True before the first False."""
    bad = np.flatnonzero(~flags)
    return int(bad[0]) if bad.size else len(flags)


def _coarse(problem, prescribed: Prescribed, q0, qd0, stride: int, tol):
    """Coarse pass (module docstring, 1) from ``q0`` (rates ``qd0``) at the first instant of
    ``prescribed``: windows of samples ``h`` apart (``h`` ≤ ``stride``; halved where even one
    step fails, doubled back after a window that succeeds), each predicted by the cubic
    Hermite curve through the last two solved samples (linearly from the start) and accepted
    up to its first sample that does not converge, is not regular, or lands farther than
    ``tol.max_step`` from its prediction.

    Returns
    -------
    index : ndarray of int
        The solved samples (increasing, from 0).
    Q, QD : ndarray, shape (len(index), n)
        Their positions and rates.
    """
    N = len(prescribed.t)
    t = prescribed.t
    weights = problem.column_weights()
    index, Q, QD = [0], [np.asarray(q0, dtype=float)], [np.asarray(qd0, dtype=float)]
    i, h, w = 0, stride, FIRST_WINDOW
    while i < N - 1:
        idx = np.arange(i + h, min(i + h * w, N - 1) + 1, h)
        if not idx.size or (idx[-1] < N - 1 and len(idx) < w):
            idx = np.append(idx, N - 1)
        if len(index) == 1:
            predicted = Q[0] + QD[0] * (t[idx] - t[0])[:, None]
        else:
            n = len(idx)
            a, b = index[-2], index[-1]
            predicted = hermite(np.full(n, t[a]), Q[-2], QD[-2], np.full(n, t[b]), Q[-1], QD[-1],
                                t[idx])
        window = take(prescribed, idx)
        Qw, converged, screws, tool = newton(problem, predicted, window, tol, COARSE_ITERATIONS)
        qd, regular = velocities(problem, screws, window, tol, tool)
        distance = np.max(np.abs(Qw - predicted) / weights, axis=1)
        good = _leading(converged & regular & (distance <= tol.max_step))
        if good == 0:
            if w > 1:
                w = 1
            elif h > 1:
                h //= 2
            else:
                break
            continue
        index.extend(int(k) for k in idx[:good])
        Q.extend(Qw[:good])
        QD.extend(qd[:good])
        i = int(idx[good - 1])
        if good == len(idx):
            w, h = min(2 * w, MAX_WINDOW), min(2 * h, stride)
        else:
            w = good
    return np.array(index), np.array(Q), np.array(QD)


def segment(problem: Problem, prescribed: Prescribed, q0, tol: Tolerances = DEFAULT):
    """The batched continuation from ``q0`` at ``prescribed.t[0]`` (module docstring, 1–3).

    Returns
    -------
    Q : ndarray, shape (N, n)
    accepted : ndarray, shape (N,) bool
        Sample k passes the per-sample acceptance from sample k − 1 (row 0: the start).
    """
    N = len(prescribed.t)
    n = len(q0)
    Q = np.full((N, n), np.nan)
    Q[0] = q0
    accepted = np.zeros(N, dtype=bool)
    accepted[0] = True
    if N == 1:
        return Q, accepted
    first = take(prescribed, slice(0, 1))
    _, _, screws0, tool0 = newton(problem, q0[None], first, tol, 0)
    qd0 = velocities(problem, screws0, first, tol, tool0)[0][0]
    coarse, Qc, QDc = _coarse(problem, prescribed, q0, qd0, STRIDE, tol)
    if len(coarse) < 2:
        return Q, accepted
    t = prescribed.t
    last = int(coarse[-1])
    fine = np.arange(1, last + 1)
    b = np.searchsorted(coarse, fine, side="left")      # fine ∈ (coarse[b − 1], coarse[b]]
    a = b - 1
    predicted = hermite(t[coarse[a]], Qc[a], QDc[a], t[coarse[b]], Qc[b], QDc[b], t[fine])
    on_coarse = fine == coarse[b]
    predicted[on_coarse] = Qc[b[on_coarse]]
    rows = take(prescribed, fine)
    Qf, converged, screws, tool = newton(problem, predicted, rows, tol, FILL_ITERATIONS)
    qd, regular = velocities(problem, screws, rows, tol, tool)
    jump = _jumps(problem, t[fine], Qf, qd, t[0], q0, qd0)
    Q[fine] = Qf
    accepted[fine] = converged & regular & (jump <= min(tol.max_step, GUARD))
    return Q, accepted


def follow(problem: Problem, motion, prescribed: Prescribed, q_start, tol: Tolerances = DEFAULT,
           progress=None):
    """:func:`kinacc.solve.position.follow`'s path, batched (module docstring); the same
    arguments, result and errors (raised by the per-sample code where it takes over)."""
    from .position import follow as per_sample

    if not batchable(problem):
        return per_sample(problem, motion, prescribed, q_start, tol, progress)
    N = len(prescribed.t)
    weights = problem.column_weights()
    Q = np.empty((N, len(problem.linkage.pairs)))
    Q[0] = q_start
    j = 0                  # Q[:j + 1] is final
    base, batched, accepted, aligned, misses = 0, None, None, False, 0
    span = N               # samples per batched segment: after a restart, twice what the
    qd = None              # last one gave (restarts cannot make the work quadratic)
    while j < N - 1:       # qd: the per-sample path's rates at Q[j], when it is stepping
        if batched is not None and j + 1 - base >= len(accepted):
            span, batched = 2 * span, None         # the segment is used up: the next one
        if batched is None:
            base = j
            rows = take(prescribed, slice(j, min(N, j + span + 1)))
            batched, accepted = segment(problem, rows, Q[j], tol)
            aligned, misses = True, 0
        i = j + 1 - base
        if aligned and accepted[i]:
            stop = i + _leading(accepted[i:])
            Q[j + 1:base + stop] = batched[i:stop]
            if progress is not None:         # after each sample, as the per-sample path
                for k in range(j + 1, base + stop - 1):
                    progress(k, N - 1)
            j = base + stop - 1
            qd = None
        else:
            if qd is None:
                qd = rates_at(problem, Q[j], take(prescribed, slice(j, j + 1)))
            Q[j + 1], qd = advance(problem, motion, Q[j], qd, float(prescribed.t[j]),
                                   take(prescribed, slice(j + 1, j + 2)), tol)
            j += 1
            gap = np.max(np.abs(Q[j] - batched[j - base]) / weights)
            aligned = bool(gap <= ALIGN)
            misses = 0 if aligned else misses + 1
            if misses >= RESUME:
                span, batched = max(MIN_SPAN, 2 * (j - base)), None
        if progress is not None:
            progress(j, N - 1)
    return Q


def continue_to(problem: Problem, motion, grid_t, Q, at, tol: Tolerances = DEFAULT):
    """Solutions at instants ``at`` (sorted), each continued from the grid sample at or
    before it as :func:`kinacc.solve.position.advance` does — predictor
    ``q_k + q̇_k (t − t_k)``, Newton, the same acceptance — for all instants at once; the
    per-sample ``advance`` where one is not accepted (it sub-steps, or raises)."""
    from .position import prescribe

    at = np.asarray(at, dtype=float)
    k = np.maximum(np.searchsorted(grid_t, at, side="right") - 1, 0)
    on_grid = np.abs(grid_t[k] - at) <= 1e-14 * np.maximum(1.0, np.abs(at))
    out = Q[k].copy()
    off = np.flatnonzero(~on_grid)
    if not off.size:
        return out
    if not batchable(problem):
        here = prescribe(problem, motion, grid_t[k[off]])
        for row, j in enumerate(off):
            start = take(here, slice(row, row + 1))
            qd = rates_at(problem, Q[k[j]], start)
            out[j], _ = advance(problem, motion, Q[k[j]], qd, float(grid_t[k[j]]),
                                prescribe(problem, motion, [at[j]]), tol)
        return out
    grid_rows = np.unique(k[off])
    here = prescribe(problem, motion, grid_t[grid_rows])
    _, _, screws, tool = newton(problem, Q[grid_rows], here, tol, 0)
    qd_grid = np.empty((len(Q), Q.shape[1]))
    qd_grid[grid_rows] = velocities(problem, screws, here, tol, tool)[0]
    targets = prescribe(problem, motion, at[off])
    start_q, start_qd = Q[k[off]], qd_grid[k[off]]
    predicted = start_q + start_qd * (at[off] - grid_t[k[off]])[:, None]
    Qa, converged, screws, tool = newton(problem, predicted, targets, tol, tol.max_iterations)
    _, regular = velocities(problem, screws, targets, tol, tool)
    jump = np.max(np.abs(Qa - predicted) / problem.column_weights(), axis=1)
    good = converged & regular & (jump <= min(tol.max_step, GUARD))
    out[off[good]] = Qa[good]
    for row in np.flatnonzero(~good):
        j = off[row]
        qd = rates_at(problem, Q[k[j]], prescribe(problem, motion, [grid_t[k[j]]]))
        out[j], _ = advance(problem, motion, Q[k[j]], qd, float(grid_t[k[j]]),
                            take(targets, slice(row, row + 1)), tol)
    return out
