"""The constraint equations of an analysis and their batched velocity/acceleration solution.

Each constraint is a walk through the link–pair graph whose end is prescribed: a loop returns to
its start (``theory.md``, closed loops) and a serial arm's walk ends at the end-effector, whose
pose is given (``theory.md``, serial chain). With ``σ = ±1`` the direction a step crosses a pair:

* velocity      ``Σ σ ω $ = V``            (V = 0 for a loop),
* acceleration  ``Σ σ α $ + L = A_R``      (A_R = 0 for a loop),
  ``L = Σ_{i<k} [σ_i ω_i $_i , σ_k ω_k $_k]`` in walk order (:func:`kinacc.geometry.screw.lie_screw`).

An end-effector walk may prescribe less than the pose (:func:`task_rows`): the position of
the tool point only, or the position and the direction of the tool's z axis.

The driven pairs' columns move to the right-hand side, and the system
``J_u x = b`` is solved for the unknown pairs at every sample at once, in the least-squares
sense with the residual checked (spherical and planar loops have rank 3).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ..core.errors import AnalysisError
from ..core.record import frozen
from ..geometry.screw import lie_screw
from ..model.linkage import Linkage
from .normal import Cholesky
from .tolerances import DEFAULT, Tolerances


def _cross(a, b):
    """``a × b`` over the last axis of two (N, 3) arrays (faster than ``np.cross`` on stacks)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=-1)


def task_rows(task: str, frame, block):
    """The rows of a partial end-effector task from the twist rows ``block = (ω ; v)``.

    With ``p`` the tool point and ``z`` the tool's z axis in the ground frame (from ``frame``,
    the tool frame reached, (N, 4, 4)), a twist ``T = (ω ; v)`` of the end-effector link gives

    * the velocity of the tool point, ``v_P = v + ω × p`` (both tasks), in the linear rows;
    * the rate of the tool axis, ``ż = ω × z`` (direction task: three rows of rank 2, the spin
      ``ω·z`` is free), in the angular rows — zero rows for a position task.

    So a task's velocity equations are ``task_rows(J q̇) = (ż* ; ṗ*)`` (``(0 ; ṗ*)``) and, the
    time derivative of ``T`` being ``Ṫ = Σ σ α $ + L`` (the reduced acceleration ``A_R``),
    its acceleration equations ``task_rows(Ṫ) + D = (z̈* ; p̈*)`` with :func:`task_drift`
    ``D``. A pose task keeps the twist rows. ``block`` is (N, 6) or (N, 6, k); the result has
    its shape.
    """
    if task == "pose":
        return block
    out = np.zeros_like(block)
    p = frame[:, :3, 3]
    column = block.ndim == 3
    w, v = block[:, :3], block[:, 3:]
    if column:                       # (N, 3, k): cross products column by column
        p = p[:, :, None]
        out[:, 3:] = v + np.cross(w, p, axisa=1, axisb=1, axisc=1)
        if task == "direction":
            out[:, :3] = np.cross(w, frame[:, :3, 2][:, :, None], axisa=1, axisb=1, axisc=1)
        return out
    out[:, 3:] = v + _cross(w, p)
    if task == "direction":
        out[:, :3] = _cross(w, frame[:, :3, 2])
    return out


def task_drift(task: str, frame, twist):
    """``D``, the terms of a partial task's acceleration equations that the link's twist
    ``T = (ω ; v)`` (N, 6) gives (:func:`task_rows`):

    * tool point: ``a_P = d/dt (v + ω × p) = v̇ + α × p + ω × v_P`` (``ṗ = v_P``), so the
      linear rows get ``ω × v_P``;
    * tool axis: ``z̈ = d/dt (ω × z) = α × z + ω × (ω × z)``, so the angular rows of a
      direction task get ``ω × (ω × z)``.
    """
    D = np.zeros_like(twist)
    if task == "pose":
        return D
    w, v = twist[:, :3], twist[:, 3:]
    D[:, 3:] = _cross(w, v + _cross(w, frame[:, :3, 3]))
    if task == "direction":
        D[:, :3] = _cross(w, _cross(w, frame[:, :3, 2]))
    return D


@frozen
class Constraint:
    """A walk with a prescribed end: ``kind`` is ``"loop"`` or ``"end_effector"``; ``task``
    (an end-effector walk) is what its end must follow (:data:`kinacc.model.motion.TASKS`)."""

    kind: str
    start: str
    steps: tuple
    task: str = "pose"

    @cached_property
    def order(self):
        """The pairs the walk crosses, in order, and the signs ``σ`` it crosses them with:
        an index array (a slice for pairs 0, 1, … in file order) and a float array, or None
        where every sign is +1."""
        pairs = [s.pair for s in self.steps]
        signs = np.array([float(s.sign) for s in self.steps])
        index = slice(0, len(pairs)) if pairs == list(range(len(pairs))) else np.array(pairs)
        return index, None if np.all(signs == 1.0) else signs

    def signs(self, n_pairs: int) -> np.ndarray:
        """Signed incidence ``σ`` of the walk over all pairs, shape (n,)."""
        sigma = np.zeros(n_pairs)
        for step in self.steps:
            sigma[step.pair] += step.sign
        return sigma


@frozen
class Problem:
    """What the solver solves: the linkage, its constraints, the unknown and driven pairs.

    ``idle`` lists the idle freedoms (:class:`kinacc.solve.idle.IdleFreedom`); the component
    pair holding each (:attr:`held`) is driven like an input, at 0, but is not part of the
    motion file's inputs.
    """

    linkage: Linkage
    constraints: tuple
    unknown: tuple
    known: tuple
    idle: tuple = ()

    @property
    def held(self) -> tuple:
        """The component pairs held to fix the idle freedoms, in index order."""
        return tuple(sorted(f.held for f in self.idle))

    @classmethod
    def build(cls, linkage: Linkage, driven, with_pose, idle=()) -> "Problem":
        """Constraints of ``linkage`` with pairs ``driven`` (indices) and, for inverse analysis,
        the end-effector's motion prescribed: ``with_pose`` True (the pose) or a task name
        (:data:`kinacc.model.motion.TASKS`); the end-effector walk comes first. The pairs
        holding the ``idle`` freedoms are driven at 0."""
        held = [f.held for f in idle]
        constraints = [Constraint("loop", _loop_start(linkage, loop), loop) for loop in linkage.loops]
        if with_pose:
            task = "pose" if with_pose is True else str(with_pose)
            constraints.insert(0, Constraint("end_effector", linkage.fixed,
                                             linkage.end_effector_path, task))
        driven = tuple(sorted(set(driven) | set(held)))
        unknown = tuple(i for i in range(len(linkage.pairs)) if i not in driven)
        return cls(linkage, tuple(constraints), unknown, driven, tuple(idle))

    def with_linkage(self, linkage: Linkage) -> "Problem":
        """The same equations on ``linkage`` (another chart of its joints, :mod:`kinacc.solve.chart`)."""
        return Problem(linkage, self.constraints, self.unknown, self.known, self.idle)

    @property
    def n_rows(self) -> int:
        return 6 * len(self.constraints)

    @property
    def task(self) -> str | None:
        """The end-effector task (:data:`kinacc.model.motion.TASKS`), None without one."""
        if self.constraints and self.constraints[0].kind == "end_effector":
            return self.constraints[0].task
        return None

    @property
    def partial(self) -> bool:
        """Whether the end-effector task prescribes less than the pose (its rows depend on the
        tool frame reached: :func:`task_rows`)."""
        return self.task in ("position", "direction")

    def task_frame(self, q, poses=None):
        """The tool frame reached at configurations ``q`` (N, n), shape (N, 4, 4), that a
        partial task's rows need; None for other problems."""
        if not self.partial:
            return None
        from .kinematics import link_poses

        linkage = self.linkage
        if poses is None:
            poses = link_poses(linkage, np.atleast_2d(q))
        return poses[linkage.end_effector] @ linkage.tool

    def _project(self, J, frame):
        """A partial task's rows (:func:`task_rows`) in place of its twist rows (rows 0–5)."""
        if not self.partial:
            return J
        if frame is None:
            raise ValueError("a partial end-effector task needs the tool frame (task_frame)")
        J[..., :6, :] = task_rows(self.task, frame, J[..., :6, :])
        return J

    def row_weights(self) -> np.ndarray:
        """Rows scaled so that linear parts are divided by the length scale, shape (6m,)."""
        w = np.ones(6)
        w[3:] = 1.0 / self.linkage.length_scale
        return np.tile(w, len(self.constraints))

    def column_weights(self) -> np.ndarray:
        """Prismatic variables expressed in length scales, shape (n,)."""
        L = self.linkage.length_scale
        return np.array([1.0 if p.is_angular else L for p in self.linkage.pairs])

    def jacobian(self, screws, frame=None) -> np.ndarray:
        """Unweighted constraint Jacobian ``[σ_k $]``, shape (N, 6m, n); a partial task's rows
        from the tool frame ``frame`` (:meth:`task_frame`)."""
        n = len(self.linkage.pairs)
        columns = np.swapaxes(screws, -1, -2)  # (N, 6, n)
        # written into a C-contiguous stack: the products of strided views downstream (the
        # rate equations' einsums) run several times slower than on contiguous rows
        J = np.empty(screws.shape[:-2] + (self.n_rows, n))
        for row, c in enumerate(self.constraints):
            np.multiply(columns, c.signs(n), out=J[..., 6 * row:6 * row + 6, :])
        return self._project(J, frame)

    def weighted_unknown(self, J) -> np.ndarray:
        """``J_u`` with rows and columns weighted (:meth:`row_weights`, :meth:`column_weights`),
        shape (N, 6m, n_u): the matrix whose condition is judged."""
        u = list(self.unknown)
        weights = self.row_weights()[:, None] * self.column_weights()[u][None, :]
        return (J if len(u) == J.shape[-1] else J[:, :, u]) * weights

    def conditions(self, screws, frame=None) -> np.ndarray:
        """cond₂ of the weighted ``J_u`` at configurations with pair screws ``screws``
        (N, n, 6) (and tool frames ``frame``, a partial task), shape (N,); 1 where no pair is
        unknown."""
        if not self.unknown:
            return np.ones(screws.shape[0])
        return condition_numbers(self.weighted_unknown(self.jacobian(screws, frame)))

    def lie_screws(self, screws, rates, frame=None) -> np.ndarray:
        """``L`` of every constraint, stacked: shape (N, 6m); for a partial task its rows
        (:func:`task_rows`) plus the drift :func:`task_drift` of the end-effector's twist."""
        parts = []
        for c in self.constraints:
            pairs, signs = c.order
            crossed = rates[:, pairs] if signs is None else rates[:, pairs] * signs
            rate_screws = screws[:, pairs] * crossed[..., None]
            lie = lie_screw(rate_screws)
            if c.kind == "end_effector" and c.task != "pose":
                if frame is None:
                    raise ValueError("a partial end-effector task needs the tool frame")
                lie = task_rows(c.task, frame, lie) + task_drift(c.task, frame,
                                                                 rate_screws.sum(axis=1))
            parts.append(lie)
        if len(parts) == 1:
            return parts[0]
        return np.concatenate(parts, axis=-1) if parts else np.zeros((rates.shape[0], 0))


def _loop_start(linkage: Linkage, loop) -> str:
    first = linkage.pairs[loop[0].pair]
    return first.parent if loop[0].sign > 0 else first.child


#: cond₂ above which :func:`condition_numbers` recomputes it from an SVD.
EXACT_CONDITION = 1e4


def condition_numbers(A) -> np.ndarray:
    """cond₂ of a stack of square matrices ``A`` (N, n, n), from the eigenvalues of ``AᵀA``.

    ``σ² = eig(AᵀA)`` costs two thirds of an SVD; its smallest eigenvalue carries an absolute
    error ~n ε σ_max², so cond₂ is accurate to ~n ε cond₂² / 2 — 7e-8 relative at cond₂ =
    :data:`EXACT_CONDITION` — and samples above it are redone by SVD, so the singularity limit
    (1e8) is judged on exact singular values. Non-square stacks go to the SVD directly.
    """
    A = np.asarray(A, dtype=float)
    if A.shape[0] == 0:
        return np.zeros(0)
    if A.shape[-1] != A.shape[-2]:
        return _svd_condition(A)
    eig = np.linalg.eigvalsh(np.swapaxes(A, -1, -2) @ A)
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = np.sqrt(eig[:, -1] / eig[:, 0])
    exact = ~(condition <= EXACT_CONDITION)
    if np.any(exact):
        condition[exact] = _svd_condition(A[exact])
    return condition


def _svd_condition(A):
    return _ratio(np.linalg.svd(A, compute_uv=False))


def _ratio(S):
    """σ_max / σ_min of singular values ``S`` (N, k), in decreasing order; inf where σ_min = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(S[:, -1] > 0, S[:, 0] / S[:, -1], np.inf)


@frozen
class LinearSolution:
    """Solution of ``J_u x = b`` at every sample."""

    x: np.ndarray          # (N, n_u), unweighted
    residual: np.ndarray   # (N,) relative residual


class RateSystem:
    """The weighted matrix ``J_u`` of every sample, factored once: inverted where it is square
    (a 6-pair arm), by the normal equations otherwise (loops of rank < 6, chains of fewer pairs; SVD
    near singular configurations).

    The velocity and the acceleration equations share ``J_u`` (``theory.md``: ``J ω = V`` and
    ``J α = A_R − L``), so one factorisation serves both right-hand sides. ``singular`` lists
    the samples whose cond₂ exceeds the limit; :attr:`condition` is computed when read.

    Parameters
    ----------
    problem : Problem
    J : ndarray, shape (N, 6m, n)
        From :meth:`Problem.jacobian`.
    """

    def __init__(self, problem: Problem, J, tol: Tolerances = DEFAULT):
        self.problem = problem
        self.tol = tol
        u = list(problem.unknown)
        self.N = J.shape[0]
        self.rw = problem.row_weights()
        self.cw = problem.column_weights()[u]
        self._condition = None
        if not u:
            self.A = None
            self._condition = np.ones(self.N)
            self.singular = np.zeros(0, dtype=int)
            return
        self.A = problem.weighted_unknown(J)
        rows, cols = self.A.shape[-2:]
        self.inverse = None
        if rows == cols:
            self._factor_square(tol)
        else:
            self._factor_svd(tol)

    def _factor_svd(self, tol):
        """Least squares (loops of rank < 6, chains with fewer than six pairs): by the normal
        equations where they are well conditioned, by SVD where not.

        ``J_u`` has full column rank wherever the analysis is regular, and its least-squares
        solution is then ``x = M⁻¹ Aᵀ b`` with ``M = AᵀA``, factored by a Cholesky
        decomposition vectorised over the samples (:class:`kinacc.solve.normal.Cholesky`),
        whose bound gives ``cond₂(A) ≤ κ ≤ u cond₂(A)``. A sample with κ at most
        :data:`EXACT_CONDITION` has cond₂(A) ≤ 1e4 for certain, and its solution from M (one
        step of iterative refinement in :meth:`solve`: the error ~ε cond₂² of the normal
        equations becomes ~ε cond₂) is the SVD's to rounding. The others (near-singular or
        singular ones) get the SVD's pseudo-inverse, singular values below ``σ_max /
        tol.condition`` dropped, and their exact cond₂. ``‖A‖_F`` (≥ σ_max) scales the
        residual.
        """
        A = self.A
        self.norm_A = np.sqrt(np.einsum("nij,nij->n", A, A))
        M = np.swapaxes(A, -1, -2) @ A
        finite = np.isfinite(M).all(axis=(1, 2))
        if not finite.all():
            M[~finite] = np.eye(A.shape[-1])
        self.normal = Cholesky(M)
        bound = np.where(finite, self.normal.bound(), np.nan)
        suspect = np.flatnonzero(~(bound <= EXACT_CONDITION))
        self.suspect = suspect
        self.singular = suspect[:0]
        if suspect.size:
            U, S, Vt = np.linalg.svd(A[suspect], full_matrices=False)
            keep = S > S[:, :1] / tol.condition
            Sinv = np.where(keep, 1.0 / np.where(keep, S, 1.0), 0.0)
            self.pseudo = np.swapaxes(Vt, -1, -2) @ (Sinv[..., None] * np.swapaxes(U, -1, -2))
            exact = _ratio(S)
            self.singular = suspect[~(exact <= tol.condition)]
            if len(suspect) == self.N:
                self._condition = exact

    def _least_squares(self, b):
        """``x`` of :meth:`_factor_svd`'s routes for right-hand sides ``b`` (N, r), weighted."""
        A = self.A
        with np.errstate(all="ignore"):
            x = self.normal.solve(np.einsum("nji,nj->ni", A, b))
            r = np.einsum("nij,nj->ni", A, x) - b
            x -= self.normal.solve(np.einsum("nji,nj->ni", A, r))
        s = self.suspect
        if s.size:
            x[s] = np.einsum("nij,nj->ni", self.pseudo, b[s])
            x[s] -= np.einsum("nij,nj->ni", self.pseudo,
                              np.einsum("nij,nj->ni", A[s], x[s]) - b[s])
        return x

    def _factor_square(self, tol):
        """Square systems (a 6-pair arm): the inverse, and which samples are singular.

        ``cond₂(A) ≤ κ_F = ‖A‖_F ‖A⁻¹‖_F ≤ n cond₂(A)``, so a sample with ``κ_F`` at or below
        the limit is regular for certain and only the others (near-singular ones) need their
        exact cond₂ (:func:`condition_numbers`) to be judged; the condition numbers of all
        samples are computed only if :attr:`condition` is read. An exactly singular matrix in
        the stack (LAPACK's zero pivot) sends the whole piece through the exact route.
        """
        A = self.A
        self.norm_A = np.sqrt(np.einsum("nij,nij->n", A, A))        # ‖A‖_F ≥ σ_max
        try:
            with np.errstate(all="ignore"):
                self.inverse = np.linalg.inv(A)
            bound = self.norm_A * np.sqrt(np.einsum("nij,nij->n", self.inverse, self.inverse))
            suspect = np.flatnonzero(~(bound <= tol.condition))
        except np.linalg.LinAlgError:
            self.inverse = np.zeros_like(A)
            suspect = np.arange(self.N)
        if suspect.size:
            exact = condition_numbers(A[suspect])
            regular = exact <= tol.condition
            if np.any(regular):
                self.inverse[suspect[regular]] = np.linalg.inv(A[suspect[regular]])
            self.inverse[suspect[~regular]] = 0.0
            self.singular = suspect[~regular]
        else:
            self.singular = suspect

    @property
    def condition(self) -> np.ndarray:
        """cond₂ of the weighted ``J_u`` at every sample, shape (N,)."""
        if self._condition is None:
            self._condition = condition_numbers(self.A)
        return self._condition

    def solve(self, rhs, *, what: str, times, check: bool = True, floor=None) -> LinearSolution:
        """Least-squares solution of ``J_u x = rhs`` (driven pairs' terms already moved over).

        The residual is relative to ``‖b‖ + ‖A‖ ‖x‖`` (weighted) plus ``floor`` (N,), the size
        of the terms that made ``rhs`` where they cancel (the acceleration equations' Lie
        products, of size ``Ω²``: a motion whose accelerations are all zero has ``b`` and
        ``x`` at rounding, and its residual must be judged against ``Ω²``, not against them).

        Raises
        ------
        AnalysisError
            At the first sample where ``J_u`` is singular (condition above ``tol.condition``)
            or the equations are inconsistent (relative residual above ``tol.consistency``).
        """
        tol = self.tol
        if self.A is None:
            return LinearSolution(np.zeros((self.N, 0)), np.zeros(self.N))
        b = rhs * self.rw
        if self.inverse is not None:
            xw = (self.inverse @ b[..., None])[..., 0]
            r = np.einsum("nij,nj->ni", self.A, xw) - b
        else:
            xw = self._least_squares(b)
            r = np.einsum("nij,nj->ni", self.A, xw) - b
        scale = np.linalg.norm(b, axis=-1) + self.norm_A * np.linalg.norm(xw, axis=-1)
        if floor is not None:
            scale = scale + floor
        residual = np.linalg.norm(r, axis=-1) / np.where(scale > 0, scale, 1.0)
        if check:
            if self.singular.size:
                k = self.singular[0]
                condition = condition_numbers(self.A[k:k + 1])[0]
                raise AnalysisError(f"singular configuration: cond(J) = {condition:.3g} "
                                    f"(limit {tol.condition:.0e}); {what} is unbounded here",
                                    t=float(times[k]))
            bad = np.flatnonzero(~(residual <= tol.consistency))
            if bad.size:
                k = bad[0]
                raise AnalysisError(f"the {what} equations are inconsistent: relative residual "
                                    f"{residual[k]:.3g} (limit {tol.consistency:.0e}); the "
                                    f"prescribed motion is not possible for this linkage",
                                    t=float(times[k]))
        return LinearSolution(xw * self.cw, residual)


def solve_rates(problem: Problem, J, rhs, *, what: str, times, tol: Tolerances = DEFAULT,
                check: bool = True) -> LinearSolution:
    """Solve ``J_u x = rhs`` for the unknown pairs at every sample (see :class:`RateSystem`)."""
    return RateSystem(problem, J, tol).solve(rhs, what=what, times=times, check=check)
