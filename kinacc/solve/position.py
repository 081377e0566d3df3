"""Position analysis: Newton iteration on the pose / loop-closure error, followed along time.

Newton step (``theory.md``, serial chain and closed loops): with ``T(q)`` the transform a walk
reaches and ``T*`` the one prescribed, ``T(q + dq) ≈ exp([J dq]) T(q)``, so each iteration solves

    J_u dq_u = log(T* · T(q)⁻¹)        (twists (ω ; v) in the ground frame)

in the weighted least-squares sense for the unknown pairs; a partial end-effector task's rows
are its tool point's error ``p* − p`` and, with a direction, its tool axis's ``z* − z``
(:func:`task_error`: ``dp = v_P dt`` and ``dz = (ω × z) dt`` to first order, the rows of
:func:`kinacc.solve.equations.task_rows`). Along the motion the solution of the
previous sample, advanced by its velocity, starts the next; a step that does not converge or
moves further than ``Tolerances.max_step`` from that prediction is halved (sub-stepping), so
the branch chosen at the start is the one followed.

:func:`follow` and :func:`advance` are this continuation one sample at a time: the reference
that :mod:`kinacc.solve.batch` (every sample at once) reproduces, and its fallback wherever a
sample needs the sub-stepping or fails — the errors raised come from here.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import AnalysisError, InputError
from ..core.record import frozen
from ..geometry.transform import invert, log_transform
from ..model.linkage import Linkage
from ..model.motion import Motion
from .equations import Problem
from .kinematics import link_poses, pair_axes, pair_screws, walk_transform
from .tolerances import DEFAULT, Tolerances


@frozen
class Prescribed:
    """What the motion prescribes at some instants (all arrays have N rows).

    Attributes
    ----------
    t : ndarray, shape (N,)
    pose : ndarray, shape (N, 4, 4) or None
        End-effector target (inverse analysis).
    V, A : ndarray, shape (N, 6m)
        Right-hand sides of the velocity and acceleration equations before the driven pairs'
        terms are moved over: the end-effector's ``V`` and ``A_R``, zeros for loops.
    q, qd, qdd : ndarray, shape (N, k)
        Driven pairs, in ``Problem.known`` order.
    """

    t: np.ndarray
    pose: np.ndarray | None
    V: np.ndarray
    A: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    def row(self, i: int) -> "Prescribed":
        return self.rows(slice(i, i + 1))

    def rows(self, index) -> Prescribed:
        """The rows ``index`` (a slice or an index array)."""
        return Prescribed(self.t[index], None if self.pose is None else self.pose[index],
                          self.V[index], self.A[index], self.q[index], self.qd[index],
                          self.qdd[index])


def prescribe(problem: Problem, motion: Motion, t) -> Prescribed:
    """Evaluate the motion at instants ``t`` (shape (N,)) for ``problem``."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    N = t.shape[0]
    V = np.zeros((N, problem.n_rows))
    A = np.zeros((N, problem.n_rows))
    pose = None
    if motion.pose is not None:
        pose, V[:, :6], A[:, :6] = motion.pose.evaluate(t)
    q, qd, qdd = motion.input_jets(t)
    if problem.held:    # held components (kinacc.solve.idle): driven at 0, among the inputs
        columns = [problem.known.index(i) for i in sorted(motion.inputs)]
        jets = []
        for given in (q, qd, qdd):
            full = np.zeros((N, len(problem.known)))
            full[:, columns] = given
            jets.append(full)
        q, qd, qdd = jets
    return Prescribed(t, pose, V, A, q, qd, qdd)


def task_error(task: str, target, reached):
    """A partial task's error rows (N, 6) from the target and reached tool frames (N, 4, 4):
    ``(0 ; p* − p)`` (position) or ``(z* − z ; p* − p)`` (direction, ``z`` the frames' third
    column)."""
    error = np.zeros(target.shape[:-2] + (6,))
    error[..., 3:] = target[..., :3, 3] - reached[..., :3, 3]
    if task == "direction":
        error[..., :3] = target[..., :3, 2] - reached[..., :3, 2]
    return error


def closure_error(problem: Problem, q, prescribed: Prescribed, poses=None):
    """Twist from where each walk ends to where it must end, ``log(T* · T(q)⁻¹)`` (a partial
    task's rows: :func:`task_error`).

    Parameters
    ----------
    q : ndarray, shape (N, n)

    Returns
    -------
    error : ndarray, shape (N, 6m)
        Ground frame, ``(ω ; v)`` per constraint.
    """
    linkage = problem.linkage
    if poses is None:
        poses = link_poses(linkage, q)
    parts = []
    for c in problem.constraints:
        if c.kind == "end_effector":
            # the end-effector walk is the tree path to its link
            reached = poses[linkage.end_effector] @ linkage.tool
            target = prescribed.pose
            if c.task != "pose":
                parts.append(task_error(c.task, target, reached))
                continue
        else:
            target = poses[c.start]
            reached = target @ walk_transform(linkage, c.steps, q)
        parts.append(log_transform(target @ invert(reached)))
    return np.concatenate(parts, axis=-1) if parts else np.zeros((q.shape[0], 0))


def closure_residual(problem: Problem, q, prescribed: Prescribed):
    """Norm of the weighted :func:`closure_error` at every sample, shape (N,); 0 without
    constraints."""
    if not problem.constraints:
        return np.zeros(len(q))
    return np.linalg.norm(closure_error(problem, q, prescribed) * problem.row_weights(), axis=-1)


@frozen
class NewtonResult:
    q: np.ndarray        # (n,)
    residual: float      # weighted error norm at q
    iterations: int
    converged: bool
    condition: float     # of the weighted J_u at q


def newton(problem: Problem, q_start, prescribed: Prescribed, tol: Tolerances = DEFAULT,
           step_limit: float | None = None) -> NewtonResult:
    """Newton iteration (module docstring) for one instant.

    Parameters
    ----------
    q_start : ndarray, shape (n,)
        Start; its driven entries are replaced by the prescribed values.
    prescribed : Prescribed
        One row.
    step_limit : float, optional
        Largest weighted correction per iteration (a trust region, for starts far away).
    """
    linkage = problem.linkage
    u = list(problem.unknown)
    rw = problem.row_weights()
    cw = problem.column_weights()[u]
    q = np.array(q_start, dtype=float)[None, :].copy()
    q[0, list(problem.known)] = prescribed.q[0]
    residual = np.inf
    condition = np.inf
    for iteration in range(tol.max_iterations + 1):
        poses = link_poses(linkage, q)
        error = closure_error(problem, q, prescribed, poses)[0] * rw
        residual = float(np.linalg.norm(error))
        if not u:
            return NewtonResult(q[0], residual, iteration, residual < tol.position, 1.0)
        J = problem.jacobian(pair_screws(linkage, pair_axes(linkage, q, poses)),
                             problem.task_frame(q, poses))[0]
        A = J[:, u] * rw[:, None] * cw[None, :]
        if residual < tol.position or iteration == tol.max_iterations or not np.isfinite(residual):
            S = np.linalg.svd(A, compute_uv=False)
            condition = float(S[0] / S[-1]) if S[-1] > 0 else np.inf
            break
        dx, *_ = np.linalg.lstsq(A, error, rcond=None)
        if step_limit is not None:
            size = np.max(np.abs(dx))
            if size > step_limit:
                dx *= step_limit / size
        q[0, u] += dx * cw
    return NewtonResult(q[0], residual, iteration, residual < tol.position, condition)


def rates_at(problem: Problem, q, prescribed: Prescribed):
    """Velocities of all pairs at one instant (for the continuation predictor), shape (n,)."""
    from .equations import solve_rates

    linkage = problem.linkage
    qq = q[None, :]
    J = problem.jacobian(pair_screws(linkage, pair_axes(linkage, qq)), problem.task_frame(qq))
    known = list(problem.known)
    rhs = prescribed.V - np.einsum("nij,nj->ni", J[:, :, known], prescribed.qd)
    sol = solve_rates(problem, J, rhs, what="velocity", times=prescribed.t, check=False)
    qd = np.zeros(len(linkage.pairs))
    qd[list(problem.unknown)] = sol.x[0]
    qd[known] = prescribed.qd[0]
    return qd


def solve_start(problem: Problem, q_near, prescribed: Prescribed, tol: Tolerances = DEFAULT):
    """Assemble the linkage at the first instant, starting from the configuration ``q_near``.

    Raises
    ------
    AnalysisError
        If Newton does not converge (the pose cannot be reached or the loop cannot close).
    """
    result = newton(problem, q_near, prescribed, tol, step_limit=0.5)
    if not result.converged:
        raise AnalysisError(_failure(problem, result, prescribed, "cannot assemble the linkage"),
                            t=float(prescribed.t[0]))
    return result.q


def follow(problem: Problem, motion: Motion, prescribed: Prescribed, q_start,
           tol: Tolerances = DEFAULT, progress=None):
    """Follow the branch through the instants of ``prescribed`` (in increasing time).

    Parameters
    ----------
    q_start : ndarray, shape (n,)
        The assembled configuration at ``prescribed.t[0]``.
    progress : callable, optional
        ``progress(done, total)`` after each sample (``done`` of ``total = N - 1`` steps),
        e.g. :class:`kinacc.report.progress.TerminalProgress`; the solver draws nothing.

    Returns
    -------
    Q : ndarray, shape (N, n)
    """
    N = prescribed.t.shape[0]
    Q = np.empty((N, len(problem.linkage.pairs)))
    Q[0] = q_start
    qd = rates_at(problem, q_start, prescribed.row(0))
    for k in range(1, N):
        Q[k], qd = advance(problem, motion, Q[k - 1], qd, float(prescribed.t[k - 1]),
                           prescribed.row(k), tol)
        if progress is not None:
            progress(k, N - 1)
    return Q


def advance(problem: Problem, motion: Motion, q, qd, t0: float, target: Prescribed,
            tol: Tolerances = DEFAULT, depth: int = 0):
    """Move the solution ``q`` (rates ``qd``) at ``t0`` to the instant of ``target``.

    Halves the interval while the step fails (module docstring).

    Returns
    -------
    q, qd : ndarray, shape (n,)
        Solution and pair rates at ``target.t[0]``.

    Raises
    ------
    AnalysisError
        After ``tol.max_bisections`` halvings, naming the instant and the reason.
    """
    t1 = float(target.t[0])
    predicted = q + qd * (t1 - t0)
    result = newton(problem, predicted, target, tol)
    weights = problem.column_weights()
    jump = float(np.max(np.abs((result.q - predicted) / weights), initial=0.0))
    if result.converged and jump <= tol.max_step and result.condition <= tol.condition:
        return result.q, rates_at(problem, result.q, target)
    if depth >= tol.max_bisections:
        raise AnalysisError(_failure(problem, result, target, "cannot follow the branch"), t=t1)
    middle = prescribe(problem, motion, [(t0 + t1) / 2.0])
    q_mid, qd_mid = advance(problem, motion, q, qd, t0, middle, tol, depth + 1)
    return advance(problem, motion, q_mid, qd_mid, float(middle.t[0]), target, tol, depth + 1)


def _failure(problem: Problem, result: NewtonResult, prescribed: Prescribed, what: str) -> str:
    kind = "pose" if problem.constraints and problem.constraints[0].kind == "end_effector" \
        else "loop-closure"
    values = ""
    if problem.known and prescribed.q.size:
        linkage = problem.linkage
        values = ", ".join(f"{linkage.pairs[i].name} = {v:.6g} "
                           f"{'rad' if linkage.pairs[i].is_angular else linkage.length_unit}"
                           for i, v in zip(problem.known, prescribed.q[0]))
    if result.converged and result.condition > DEFAULT.condition:
        reason = f"singular configuration, cond(J) = {result.condition:.3g}"
        reason += f" (inputs {values})" if values else ""
    elif not result.converged:
        reason = (f"Newton did not converge: {kind} residual {result.residual:.3g} after "
                  f"{result.iterations} iterations, cond(J) = {result.condition:.3g}")
        if values:
            reason += f" (inputs {values}: beyond the linkage's range of motion?)"
        elif kind == "pose":
            reason += " — the pose may be outside the workspace"
    else:
        reason = "the solution jumps between branches (two branches meet here)"
        reason += f" (inputs {values})" if values else ""
    return f"{what}: {reason}"


#: Largest weighted loop-closure residual of the reference configuration (rounding is ~1e-15).
REFERENCE_CLOSURE = 1e-9


def check_reference_closure(linkage: Linkage, reference, where=None) -> float:
    """Loop-closure residual at the reference configuration a ``pairs:`` file draws; an input
    error above :data:`REFERENCE_CLOSURE` (raised by ``where.error``, or naming the linkage's
    file and key ``pairs`` when ``where`` is None).

    Every loop closes there by construction (:mod:`kinacc.input.pair_form`); this guards the
    construction. ``reference[i]`` is pair i's value there (a sequence in pair order, as
    :attr:`~kinacc.model.linkage.Linkage.reference`, or a mapping pair index → value).

    Returns
    -------
    residual : float
        Weighted (rad and length / length scale), largest over the loops.
    """
    if not linkage.is_closed:
        return 0.0
    problem = Problem.build(linkage, (), with_pose=False)
    q0 = np.array([[reference[i] for i in range(len(linkage.pairs))]])
    error = closure_error(problem, q0, prescribed=None)[0] * problem.row_weights()
    per_loop = np.linalg.norm(error.reshape(-1, 6), axis=-1)
    worst = int(np.argmax(per_loop))
    if per_loop[worst] > REFERENCE_CLOSURE:
        loop = linkage.loops[worst]
        names = ", ".join(linkage.pairs[s.pair].name for s in loop)
        message = (f"the reference configuration is not assembled: the loop through "
                   f"pairs {names} does not close (residual {per_loop[worst]:.3g}, limit "
                   f"{REFERENCE_CLOSURE:g}); give every axis and point with all links "
                   "in one assembled position")
        if where is None:
            raise InputError(message, file=linkage.source, key="pairs")
        raise where.error(message)
    return float(per_loop[worst])
