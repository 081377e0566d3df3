"""Mobility: how many inputs a closed linkage needs, from the rank of its loop equations (and,
with an end-effector task, whether the task and the inputs determine every pair: :func:`check_task`).

At an assembled configuration the loop equations ``Σ σ ω $ = 0`` of all loops, stacked, form
``J ω = 0`` with ``J`` of shape (6m, n) over all n pairs (``theory.md``, closed loops). The
linkage's (instantaneous) mobility is the dimension of their solution space,

    M = n − rank(J),

and a motion is well posed when it drives exactly M pairs and the columns of the other pairs,
``J_u``, have full column rank (the inputs determine everything else). The rank is the number
of singular values above ``Tolerances.rank`` times the largest, on the weighted equations
(:meth:`kinacc.solve.equations.Problem.row_weights`).

At a singular configuration the rank drops and the mobility found there is too large; so when
the check fails at the start configuration, the generic rank is taken as the largest over a few
assemblies found without the inputs (seeded Newton from random starts), and only a count that
is wrong generically is an input error; otherwise the start is a singular configuration
(an :class:`AnalysisError`).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..core.errors import AnalysisError, InputError
from .equations import Problem
from .kinematics import pair_axes, pair_screws
from .position import Prescribed
from .tolerances import DEFAULT, Tolerances

#: Assemblies tried for the generic rank (the start guess, then seeded random starts).
GENERIC_STARTS = 8
GENERIC_SEED = 31415
#: Input sets listed as suggestions at most; combinations examined at most.
SUGGESTIONS = 4
MAX_COMBINATIONS = 5000


def weighted_jacobian(problem: Problem, q) -> np.ndarray:
    """Weighted loop-equation matrix of all pairs at configuration ``q`` (shape (n,)):
    rows scaled by :meth:`Problem.row_weights`, prismatic columns by the length scale.

    Returns
    -------
    J : ndarray, shape (6m, n)
    """
    linkage = problem.linkage
    qq = np.asarray(q, dtype=float)[None, :]
    J = problem.jacobian(pair_screws(linkage, pair_axes(linkage, qq)), problem.task_frame(qq))[0]
    return J * problem.row_weights()[:, None] * problem.column_weights()[None, :]


def numeric_rank(A: np.ndarray, tol: Tolerances = DEFAULT) -> int:
    """Number of singular values of ``A`` above ``tol.rank`` times the largest."""
    if A.size == 0:
        return 0
    S = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(S > tol.rank * S[0])) if S[0] > 0 else 0


def _free(problem: Problem) -> Problem:
    """The same equations with no pair driven."""
    return Problem(problem.linkage, problem.constraints, tuple(range(len(problem.linkage.pairs))), ())


def _free_prescribed(prescribed: Prescribed) -> Prescribed:
    empty = np.zeros((prescribed.t.shape[0], 0))
    return Prescribed(prescribed.t, prescribed.pose, prescribed.V, prescribed.A, empty, empty, empty)


def free_assemblies(problem: Problem, prescribed: Prescribed, guess, tol: Tolerances = DEFAULT):
    """Assembled configurations with no pair driven: Newton from ``guess`` and from seeded
    random starts (:data:`GENERIC_STARTS` in all). Possibly empty.

    Returns
    -------
    list of ndarray, shape (n,)
    """
    linkage = problem.linkage
    free, row = _free(problem), _free_prescribed(prescribed)
    rng = np.random.default_rng(GENERIC_SEED)
    angular = np.array([p.is_angular for p in linkage.pairs])
    n = len(linkage.pairs)
    starts = [np.asarray(guess, dtype=float)]
    for _ in range(GENERIC_STARTS - 1):
        starts.append(np.where(angular, rng.uniform(-math.pi, math.pi, n),
                               rng.uniform(-1, 1, n) * linkage.length_scale))
    # all starts at once: the per-sample newton's step, trust region and stop
    from .branch import _repeat, newton_from

    Q, residual = newton_from(free, np.array(starts), _repeat(row, len(starts)), tol,
                              tol.max_iterations, step_limit=0.5)
    return [q for q, r in zip(Q, residual) if r < tol.position]


def _input_sets(Js, mobility: int, names, tol: Tolerances, limit: int) -> list:
    """Up to ``limit`` sets of ``mobility`` pairs that could be the inputs: at one of the
    assemblies (matrices ``Js``) the other columns then have full column rank."""
    n = len(names)
    if mobility <= 0 or mobility > n:
        return []
    out = []
    for k, chosen in enumerate(itertools.combinations(range(n), mobility)):
        if k >= MAX_COMBINATIONS or len(out) >= limit:
            break
        rest = [j for j in range(n) if j not in chosen]
        if any(numeric_rank(J[:, rest], tol) == len(rest) for J in Js):
            out.append([names[j] for j in chosen])
    return out


def _suggest(Js, mobility, names, tol) -> str:
    """``"; any one of A, B could be the input"`` or ``"; for example {A, B} or {A, C}"``."""
    sets = _input_sets(Js, mobility, names, tol, len(names) if mobility == 1 else SUGGESTIONS)
    if not sets:
        return ""
    if mobility == 1:
        return f"; any one of {', '.join(s[0] for s in sets)} could be the input"
    return "; for example " + " or ".join("{" + ", ".join(s) + "}" for s in sets)


def _where(problem: Problem, motion) -> dict:
    lines = getattr(motion, "lines", {}) if motion is not None else {}
    return {"file": problem.linkage.source, "line": lines.get("motion.inputs"),
            "key": "motion.inputs"}


def _input_names(problem: Problem) -> str:
    names = [problem.linkage.pairs[i].name for i in problem.known]
    return ", ".join(names) if names else "none"


def _input_values(problem: Problem, prescribed: Prescribed) -> str:
    linkage = problem.linkage
    parts = [f"{linkage.pairs[i].name} = {value:.6g} "
             f"{'rad' if linkage.pairs[i].is_angular else linkage.length_unit}"
             for i, value in zip(problem.known, prescribed.q[0])]
    return ", ".join(parts) if parts else "none"


def _generic(problem: Problem, prescribed: Prescribed, configurations, tol):
    """Loop-equation matrices at ``configurations`` and the generic ranks (the largest).

    Returns
    -------
    Js : list of ndarray, shape (6m, n)
    rank, rank_u : int
        Of all pairs' columns, and of the undriven pairs' columns.
    """
    unknown = list(problem.unknown)
    Js = [weighted_jacobian(problem, q) for q in configurations]
    ranks = [(numeric_rank(J, tol), numeric_rank(J[:, unknown], tol)) for J in Js]
    rank = max(r for r, _ in ranks)
    rank_u = max(r for _, r in ranks)
    return Js, rank, rank_u


def _check_generic(problem, prescribed, Js, rank, rank_u, motion, tol) -> None:
    """The input errors: a wrong count, or inputs that leave freedoms undetermined."""
    n = len(problem.linkage.pairs)
    t = float(prescribed.t[0])
    names = problem.linkage.pair_names
    mobility, k, n_u = n - rank, len(problem.known), len(problem.unknown)
    where = _where(problem, motion)
    why = f"{n} pairs − rank {rank} of the loop equations, at t = {t:g} s"
    if mobility == 0:
        raise InputError(f"this linkage cannot move: its mobility is 0 ({why}), it is a "
                         "structure; check the axes and points (or the DH table)", **where)
    if mobility != k:
        raise InputError(f"this linkage needs {mobility} input{'s' if mobility != 1 else ''} (its "
                         f"mobility: {why}), but {k} pair{'s are' if k != 1 else ' is'} driven "
                         f"({_input_names(problem)})" + _suggest(Js, mobility, names, tol), **where)
    if rank_u < n_u:
        free = n_u - rank_u
        raise InputError(f"the inputs {_input_names(problem)} do not determine the other pairs: "
                         f"{free} freedom{'s' if free != 1 else ''} stay{'' if free != 1 else 's'} "
                         f"undetermined (the undriven pairs' columns have rank {rank_u} < {n_u}, "
                         f"at t = {t:g} s); choose other inputs" + _suggest(Js, k, names, tol),
                         **where)


def check_count(problem: Problem, prescribed: Prescribed, guess, motion=None,
                tol: Tolerances = DEFAULT) -> None:
    """The number of inputs against the generic mobility, before any assembly with the inputs
    is attempted (cheap: :data:`GENERIC_STARTS` Newton solves with nothing driven).

    A problem with an end-effector task is counted by :func:`check_task` instead: its
    equations are the loops' and the task's together.

    Raises
    ------
    InputError
        The count is wrong, or the linkage is a structure. Nothing is raised when no assembly
        is found at all (the analysis then says it cannot assemble).
    """
    if problem.task is not None:
        check_task(problem, motion, tol, prescribed, guess)
        return
    if not problem.linkage.is_closed:
        return
    assemblies = free_assemblies(problem, prescribed, guess, tol)
    if not assemblies:
        return
    Js, rank, _ = _generic(problem, prescribed, assemblies, tol)
    n_u = len(problem.unknown)
    _check_generic(problem, prescribed, Js, rank, n_u, motion, tol)  # rank_u = n_u: count only


def loop_assemblies(problem: Problem, prescribed: Prescribed, guess, tol: Tolerances = DEFAULT):
    """Configurations where every loop of ``problem``'s linkage closes, nothing driven and no
    task (:func:`free_assemblies` of the loops alone): where a task's rank is judged."""
    linkage = problem.linkage
    loops = Problem.build(linkage, (), with_pose=False)
    N = prescribed.t.shape[0]
    zero = np.zeros((N, loops.n_rows))
    empty = np.zeros((N, 0))
    rows = Prescribed(prescribed.t, None, zero, zero, empty, empty, empty)
    return free_assemblies(loops, rows, guess, tol)


def task_configurations(problem: Problem, prescribed: Prescribed = None, guess=None,
                        tol: Tolerances = DEFAULT) -> list:
    """Generic configurations for the rank of a task's equations: :data:`GENERIC_STARTS`
    seeded ones for an open chain (every configuration is an assembly), the loops'
    assemblies (:func:`loop_assemblies`) for a closed linkage."""
    linkage = problem.linkage
    n = len(linkage.pairs)
    if linkage.is_closed:
        if prescribed is None:
            return []
        start = np.zeros(n) if guess is None else guess
        return loop_assemblies(problem, prescribed, start, tol)
    rng = np.random.default_rng(GENERIC_SEED)
    angular = np.array([p.is_angular for p in linkage.pairs])
    return [np.where(angular, rng.uniform(-math.pi, math.pi, n),
                     rng.uniform(-1, 1, n) * linkage.length_scale) for _ in range(GENERIC_STARTS)]


def check_task(problem: Problem, motion=None, tol: Tolerances = DEFAULT, prescribed=None,
               guess=None, configurations=None) -> None:
    """An end-effector task, with the loops and the driven pairs, determines the other pairs.

    The equations ``J_u ω_u = V − J_in ω_in`` (``theory.md``; the end-effector task's rows
    and every loop's) determine the n_u unknown pair rates only when ``J_u`` has full column
    rank. The generic ranks (the largest at :func:`task_configurations`, or at
    ``configurations``) are r, of all pairs' columns — the number of independent equations of
    the loops and the task (a position task has 3, a position and direction task 5, a pose 6,
    fewer for a planar or spherical linkage) — and r_u, of the unknown pairs' columns. With
    n_u > r the problem is redundant for the task (a continuum of solutions, a self-motion):
    n_u − r more pairs must be prescribed under ``inputs``. With n_u < r the task and the
    driven pairs over-determine it. With n_u = r but r_u < n_u, the driven pairs are ones the
    task already fixes: other pairs must be chosen. A closed linkage whose loops alone have
    rank n is a structure.

    Raises
    ------
    InputError
        With the counts and pairs that could be prescribed.
    """
    linkage = problem.linkage
    if configurations is None:
        configurations = task_configurations(problem, prescribed, guess, tol)
    if not configurations:
        return
    n, unknown = len(linkage.pairs), list(problem.unknown)
    Js = [weighted_jacobian(problem, q) for q in configurations]
    rank = max(numeric_rank(J, tol) for J in Js)
    rank_u = max(numeric_rank(J[:, unknown], tol) for J in Js)
    n_u = len(unknown)
    if rank_u == n_u and n_u == rank:
        return
    lines = getattr(motion, "lines", {}) if motion is not None else {}
    key = "motion.inputs" if "motion.inputs" in lines else "motion.end_effector"
    where = {"file": linkage.source, "line": lines.get(key), "key": key}
    names = linkage.pair_names
    s = "s" if rank != 1 else ""
    equations = f"{rank} independent equation{s} of the end-effector task"
    if linkage.is_closed:
        loops = max(numeric_rank(J[6:], tol) for J in Js)
        if loops == n:
            raise InputError(f"this linkage cannot move: its loops alone fix all {n} pairs "
                             f"(rank {loops} of the loop equations), it is a structure; check "
                             "the axes and points", **where)
        equations = (f"{rank} independent equation{s} ({loops} of the loops, {rank - loops} of "
                     "the end-effector task)")
    what = "the linkage" if linkage.is_closed else "the arm"
    if n_u < rank:
        k, spare = len(problem.known), n - rank
        fix = ("remove 'inputs'" if spare == 0 else
               f"drive at most {spare} pair{'s' if spare != 1 else ''}")
        have = f"the loops and the end-effector task have {rank}" if linkage.is_closed else \
            f"the end-effector task has {rank}"
        raise InputError(f"{have} independent equation{s} and fix{'' if linkage.is_closed else 'es'} "
                         f"{rank} of the {n} pairs, but {k} {'is' if k == 1 else 'are'} driven "
                         f"({_input_names(problem)}): the task over-determines {what}; {fix}",
                         **where)
    if n_u > rank:
        extra = n_u - rank
        hint = _suggest([J[:, unknown] for J in Js], extra, [names[i] for i in unknown], tol)
        raise InputError(f"{n_u} unknown pair{'s' if n_u != 1 else ''} but {equations}: a "
                         f"continuum of solutions ({what} is redundant by {extra}); prescribe "
                         f"{extra} more pair{'s' if extra != 1 else ''} under 'inputs' beside "
                         f"'end_effector'" + hint.replace("could be the input", "will do"), **where)
    free = n_u - rank_u
    raise InputError(f"the end-effector task already fixes the inputs {_input_names(problem)}, "
                     f"so {free} freedom{'s' if free != 1 else ''} "
                     f"stay{'' if free != 1 else 's'} undetermined; "
                     f"choose other inputs" + _suggest(Js, len(problem.known), names, tol)
                     .replace("could be the input", "will do"), **where)


def check_mobility(problem: Problem, q, prescribed: Prescribed, motion=None, guess=None,
                   tol: Tolerances = DEFAULT) -> int:
    """Check that ``problem`` drives as many pairs as the linkage's mobility, independent ones.

    Parameters
    ----------
    q : ndarray, shape (n,)
        An assembled configuration at the instant of ``prescribed`` (one row).
    motion : Motion, optional
        For the line of ``motion.inputs`` in messages.
    guess : ndarray, shape (n,), optional
        Where the search for other assemblies starts (default ``q``).

    Returns
    -------
    mobility : int

    Raises
    ------
    InputError
        The number of inputs differs from the mobility, or the inputs are not independent,
        also at generic assemblies (module docstring).
    AnalysisError
        Only at ``q`` itself the rank is lower: the start is a singular configuration.
    """
    if not problem.linkage.is_closed:
        return len(problem.known)
    Js, rank, rank_u = _generic(problem, prescribed, [q], tol)
    n = len(problem.linkage.pairs)
    if n - rank == len(problem.known) and rank_u == len(problem.unknown):
        return n - rank
    if problem.task is not None:
        others = loop_assemblies(problem, prescribed, q if guess is None else guess, tol)
        check_task(problem, motion, tol, configurations=[q] + others)
    else:
        others = free_assemblies(problem, prescribed, q if guess is None else guess, tol)
        Js, rank, rank_u = _generic(problem, prescribed, [q] + others, tol)
        _check_generic(problem, prescribed, Js, rank, rank_u, motion, tol)
    S = np.linalg.svd(Js[0][:, list(problem.unknown)], compute_uv=False)
    condition = S[0] / S[-1] if S[-1] > 0 else math.inf
    given = (f"inputs {_input_values(problem, prescribed)}" if problem.known or problem.task is None
             else "the end-effector task")
    raise AnalysisError(f"the start is a singular configuration (cond(J) = {condition:.3g}) with "
                        f"{given}; start the motion elsewhere", t=float(prescribed.t[0]))


def unassembled(problem: Problem, prescribed: Prescribed, guess, error: AnalysisError,
                motion=None, tol: Tolerances = DEFAULT):
    """Explain why the linkage could not be assembled at the start, and raise.

    Assembled without its inputs, a linkage whose inputs are wrong gets the input error of
    :func:`check_mobility`; one whose inputs are right cannot reach the prescribed input values:
    an :class:`AnalysisError` naming the instant and the values.

    Raises
    ------
    InputError or AnalysisError
        Always.
    """
    if not problem.linkage.is_closed:
        raise error
    t = float(prescribed.t[0])
    if problem.task is not None:
        assemblies = loop_assemblies(problem, prescribed, guess, tol)
        if assemblies:
            check_task(problem, motion, tol, configurations=assemblies)
        inputs = (f" with inputs {_input_values(problem, prescribed)}" if problem.known else "")
        raise AnalysisError(f"cannot assemble the linkage{inputs} with the end-effector at its "
                            "prescribed start: no configuration found closes every loop with "
                            "the end-effector there (outside the workspace, or a task the "
                            "linkage cannot follow?)", t=t)
    assemblies = free_assemblies(problem, prescribed, guess, tol)
    if not assemblies:
        raise AnalysisError("cannot assemble the linkage: its loops do not close in any "
                            "configuration tried (even with no pair driven); check the "
                            "dimensions", t=t)
    Js, rank, rank_u = _generic(problem, prescribed, assemblies, tol)
    _check_generic(problem, prescribed, Js, rank, rank_u, motion, tol)
    raise AnalysisError(f"cannot assemble the linkage with inputs {_input_values(problem, prescribed)}: "
                        "the loops do not close for these input values (beyond the linkage's "
                        "range of motion?)", t=t)
