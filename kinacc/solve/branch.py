"""Branches: every solution of the position equations at an instant, and which one to follow.

A serial arm has up to 8 inverse solutions (6R), a four-bar 2 assemblies per input
(``theory.md``, position analysis and branches). :func:`enumerate_solutions` finds them:
by a closed form where one is registered in :data:`CLOSED_FORMS`, otherwise by a numeric
multi-start search (Newton from seeded random starts, distinct solutions kept), in which case
the list may be incomplete and says so. :func:`select` picks the one a :class:`Branch` names.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.errors import AnalysisError, InputError
from ..model.motion import Branch
from .equations import Problem
from .position import Prescribed
from .solution import DISTINCT, Solution, Solutions, distance, wrap
from .tolerances import DEFAULT, Tolerances

#: Starts of the numeric search, and the seed that makes it repeatable.
SEARCH_STARTS = 256
SEARCH_SEED = 20261212
#: Newton iterations per start (from a random start, convergence takes 10–30) and the trust
#: region of each step (weighted units: rad, or length scales).
SEARCH_ITERATIONS = 60
SEARCH_STEP_LIMIT = 0.5
#: Closed-form solvers: functions ``(problem, prescribed) -> list[Solution] | None``, tried in
#: order; ``None`` means "this linkage is not of my kind".
CLOSED_FORMS: list = []


def enumerate_solutions(problem: Problem, prescribed: Prescribed,
                        tol: Tolerances = DEFAULT) -> Solutions:
    """All solutions at the instant of ``prescribed`` (one row).

    Returns
    -------
    Solutions
        Sorted by the pair variables (lexicographically, rounded), so indices are stable.
    """
    if not problem.unknown and not problem.constraints:
        # a serial chain with every pair driven (forward analysis): one configuration, given
        q = np.zeros(len(problem.linkage.pairs))
        q[list(problem.known)] = prescribed.q[0]
        return Solutions((Solution(wrap(problem, q), None, 1.0),), True, "every pair driven")
    _register_closed_forms()
    for closed_form in CLOSED_FORMS:
        found = closed_form(problem, prescribed)
        if found is not None:
            return Solutions(tuple(found), True, closed_form.__doc__.splitlines()[0] if closed_form.__doc__ else "closed form")
    return Solutions(tuple(_search(problem, prescribed, tol)), False,
                     f"numeric search from {SEARCH_STARTS} seeded starts")


def _search(problem: Problem, prescribed: Prescribed, tol: Tolerances,
            starts: int = SEARCH_STARTS) -> list:
    """Newton (the step of :func:`kinacc.solve.position.newton`, trust region 0.5) from ``starts``
    seeded random configurations at once; the distinct converged, non-singular solutions."""
    from .kinematics import pair_axes, pair_screws

    linkage = problem.linkage
    rng = np.random.default_rng(SEARCH_SEED)
    n = len(linkage.pairs)
    scale = linkage.length_scale
    angular = [p.is_angular for p in linkage.pairs]
    Q = np.array([np.where(angular, rng.uniform(-math.pi, math.pi, n), rng.uniform(-scale, scale, n))
                  for _ in range(starts)]).reshape(starts, n)
    Q[:, list(problem.known)] = prescribed.q[0]
    Q, residual = newton_from(problem, Q, _repeat(prescribed, starts), tol, SEARCH_ITERATIONS)
    converged = np.flatnonzero(residual < tol.position)
    found = []
    if converged.size:
        q = Q[converged]
        from .chart import chart_screws    # S joints: judged in charts centred at each solution

        screws = chart_screws(problem, q, pair_screws(linkage, pair_axes(linkage, q)))
        condition = problem.conditions(screws, problem.task_frame(q))
        for row, c in zip(wrap(problem, q), condition):
            if not c <= tol.condition:
                continue
            if all(distance(problem, row, s.q) > DISTINCT for s in found):
                found.append(Solution(row, None, float(c)))
    found.sort(key=lambda s: tuple(np.round(s.q, 6)))
    return found


def newton_from(problem: Problem, Q, rows: Prescribed, tol: Tolerances = DEFAULT,
                iterations: int = SEARCH_ITERATIONS, step_limit: float = SEARCH_STEP_LIMIT):
    """Newton (the step of :func:`kinacc.solve.position.newton`: the least-squares solution of
    ``J_u dq_u = log(T* · T(q)⁻¹)``, minimum-norm where ``J_u`` is rank-deficient, each step
    cut to ``step_limit`` weighted) from the starts ``Q`` (M, n) at once, each at the instant
    of its row of ``rows``; a start stops once its residual is below ``tol.position``.

    Returns
    -------
    Q : ndarray, shape (M, n)
    residual : ndarray, shape (M,)
        Weighted; inf where it never became finite.
    """
    from .kinematics import link_poses, pair_axes, pair_screws
    from .position import closure_error

    linkage = problem.linkage
    Q = np.array(Q, dtype=float)
    u = list(problem.unknown)
    rw = problem.row_weights()
    cw = problem.column_weights()[u]
    residual = np.full(len(Q), np.inf)
    active = np.arange(len(Q))
    for iteration in range(iterations + 1):
        if not active.size:
            break
        q = Q[active]
        error = closure_error(problem, q, _take(rows, active), link_poses(linkage, q)) * rw
        residual[active] = np.linalg.norm(error, axis=-1)
        going = (residual[active] >= tol.position) & np.isfinite(residual[active])
        active, q, error = active[going], q[going], error[going]
        if iteration == iterations or not active.size or not u:
            break
        J = problem.jacobian(pair_screws(linkage, pair_axes(linkage, q)), problem.task_frame(q))
        A = problem.weighted_unknown(J)
        dx = (np.linalg.pinv(A) @ error[..., None])[..., 0]
        size = np.max(np.abs(dx), axis=-1)
        dx *= np.minimum(1.0, step_limit / np.where(size > 0, size, 1.0))[:, None]
        Q[np.ix_(active, u)] += dx * cw
    return Q, residual


def _repeat(prescribed: Prescribed, count: int) -> Prescribed:
    """One instant's prescription repeated ``count`` times."""
    rep = lambda a: None if a is None else np.repeat(a[:1], count, axis=0)
    return Prescribed(rep(prescribed.t), rep(prescribed.pose), rep(prescribed.V),
                      rep(prescribed.A), rep(prescribed.q), rep(prescribed.qd),
                      rep(prescribed.qdd))


def _take(prescribed: Prescribed, index) -> Prescribed:
    return prescribed.rows(index)


def select(problem: Problem, solutions: Solutions, branch: Branch) -> Solution:
    """The solution ``branch`` names: by index, by name, or nearest to ``branch.near``.

    Raises
    ------
    InputError
        An index out of range or an unknown name (the list is the user's to choose from).
    AnalysisError
        No solution at all.
    """
    items = solutions.items
    if not items:
        raise AnalysisError("no solution of the position equations: the linkage cannot be "
                            "assembled (or the pose is out of reach)", t=None)
    if branch.index is not None:
        if not 0 <= branch.index < len(items):
            raise InputError(f"branch index {branch.index} does not exist: there are "
                             f"{len(items)} solutions (0–{len(items) - 1}); see 'kinacc branches'")
        return items[branch.index]
    if branch.name is not None:
        names = [s.name for s in items if s.name]
        for s in items:
            if s.name == branch.name:
                return s
        raise InputError(f"no branch named '{branch.name}' here"
                         + (f"; the branches are {', '.join(names)}" if names else
                            "; this linkage's branches have no names, choose by index"))
    if branch.near:
        target = np.zeros(len(problem.linkage.pairs))
        mask = np.zeros(len(target), dtype=bool)
        for index, value in branch.near.items():
            target[index], mask[index] = value, True
        def gap(s):
            q = np.where(mask, s.q, target)
            if problem.linkage.joints and not mask.all():    # by the named pairs' values
                return float(np.max(np.abs(q - target) / problem.column_weights()))
            return distance(problem, q, target)
        return min(items, key=gap)
    return items[0]


def selected_index(problem: Problem, solutions: Solutions, q) -> int | None:
    """Index of the solution equal to configuration ``q`` (modulo 2π), if any."""
    for index, s in enumerate(solutions.items):
        if distance(problem, s.q, q) < 1e-6:
            return index
    return None


def _register_closed_forms():
    """Fill :data:`CLOSED_FORMS` on first use (the loop closed forms, then the wrist arms'), so
    that importing this module stays cheap; the closed forms import only :mod:`.solution`."""
    global _REGISTERED
    if _REGISTERED:
        return
    from .closed_forms import planar_four_bars, spherical_four_bars
    from .wrist import closed_form

    CLOSED_FORMS.extend(f for f in (planar_four_bars, spherical_four_bars, closed_form)
                        if f not in CLOSED_FORMS)
    _REGISTERED = True


_REGISTERED = False
