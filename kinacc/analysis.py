"""The pipeline: position → velocity → acceleration → Adams-style, for one linkage and motion.

:func:`analyse` is the library's entry point; the CLI and the report only call it and read its
:class:`Result`. The position stage is an array operation for wrist-partitioned arms (closed form at every
sample, the branch matched sample to sample) and a batched Newton continuation otherwise
(:mod:`kinacc.solve.batch`: all samples at once, the per-sample path where a sample needs it);
the velocity, acceleration and Adams-style stages are array operations over the reported
samples, in batches of :data:`CHUNK` samples so that memory stays bounded on long grids.

Memory: the position stage keeps only the solved pair variables (8·n bytes per sample) and
evaluates the motion :data:`CHUNK` samples at a time; the rates stage needs ~4.5 kB per sample of
a 6-pair arm while it works and its :class:`Result` keeps ~2.2 kB. :func:`analyse` returns one
Result for all samples (so its memory grows with them); :func:`analyse_chunks` yields it in
pieces of :data:`CHUNK` samples, which the CLI writes out one after the other: a 1,000,000-sample
FANUC run streamed as CSV peaked at 190 MB resident (measured with ``/usr/bin/time -v``).
"""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property
from itertools import chain

import numpy as np

from .core.errors import AnalysisError, InputError
from .core.record import frozen
from .geometry.adams import adams_style, perpendicular_difference
from .geometry.screw import lie_product
from .model.linkage import Linkage
from .model.motion import Branch, Motion, TimeGrid
from .model.smoothness import check_motion
from .solve.batch import continue_to, follow
from .solve.equations import Problem, RateSystem
from .solve.kinematics import screws_at
from .solve.position import (
    check_reference_closure,
    closure_residual,
    prescribe,
    solve_start,
)
from .solve.tolerances import DEFAULT, Tolerances

#: Samples per batch of the motion evaluation, the wrist closed form and the rates stage, and per
#: piece yielded by :func:`analyse_chunks`: ~4.5 kB × 10,000 ≈ 45 MB of working memory, small
#: enough to stay in cache-friendly sizes (the rates stage runs at ~8 µs/sample in such pieces,
#: ~19 µs in one piece of 100,000) and large enough that numpy's per-call overhead is negligible.
CHUNK = 10_000


@frozen
class Result:
    """Per-sample results (Pinocchio's ``Data``); N samples, n pairs in file order.

    What the stages compute is stored; what follows from it (axes, ``E``, the link states,
    condition numbers) is derived when first read and kept, so that a long analysis whose
    reader wants only some of it does not pay for the rest.

    Attributes
    ----------
    problem : Problem
        The equations solved (the linkage, its driven and unknown pairs).
    motion : Motion
        The motion analysed.
    t : ndarray, shape (N,)
    q, qd, qdd : ndarray, shape (N, n)
        Pair positions, rates and relative accelerations (SI-with-radians, file lengths).
    screws : ndarray, shape (N, n, 6)
        Unit pair screws in the ground frame.
    adams : ndarray, shape (N, n, 3)
        Adams-style vectors ``α#``.
    branch_switches : tuple of kinacc.solve.tracking.BranchSwitch
        Where the followed path passed from one branch to another (only when allowed).
    axes : ndarray, shape (N, n, 3)
        (derived) Unit vector of each pair's axis (the sliding direction for P pairs).
    difference : ndarray, shape (N, n, 3)
        (derived) ``E = α# − α s``, perpendicular to the axis.
    twists, accelerations : dict of str → ndarray, shape (N, 6)
        (derived) Absolute velocity state and reduced acceleration state of every link.
    condition : ndarray, shape (N,)
        (derived) cond₂(J) of the weighted equations for the unknown pairs.
    residual : ndarray, shape (N,)
        (derived) Weighted pose / loop-closure residual of the position solution.
    """

    problem: Problem
    motion: Motion
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    screws: np.ndarray
    adams: np.ndarray
    branch_switches: tuple = ()

    @property
    def linkage(self) -> Linkage:
        return self.problem.linkage

    @cached_property
    def axes(self) -> np.ndarray:
        """The screw's angular part for R and H pairs, its linear part for P pairs."""
        prismatic = np.array([pair.kind == "P" for pair in self.linkage.pairs])
        return np.where(prismatic[:, None], self.screws[..., 3:], self.screws[..., :3])

    @cached_property
    def difference(self) -> np.ndarray:
        return perpendicular_difference(self.adams, self.qdd, self.screws[..., :3])

    @cached_property
    def _link_states(self):
        return link_states(self.linkage, self.screws, self.qd, self.qdd)

    @property
    def twists(self) -> dict:
        return self._link_states[0]

    @property
    def accelerations(self) -> dict:
        return self._link_states[1]

    @cached_property
    def condition(self) -> np.ndarray:
        return self.problem.conditions(self.screws, self.problem.task_frame(self.q))

    @cached_property
    def residual(self) -> np.ndarray:
        return closure_residual(self.problem, self.q, prescribe(self.problem, self.motion, self.t))

    @property
    def adams_magnitude(self) -> np.ndarray:
        """``|α#|`` of every pair, shape (N, n) — what Adams prints by default."""
        return np.linalg.norm(self.adams, axis=-1)


def load(source: str, motion: str | None = None, given=None):
    """Read a linkage file: a path, or the name of a shipped example (``fanuc``, ``four-bar``,
    a file stem of ``kinacc examples``), as the command line accepts it; or a URDF robot
    description (``.urdf``) with ``motion``, a linkage file holding its motion
    (:mod:`kinacc.input.urdf_form`). ``given`` (name → value, e.g. ``{"crank": "45mm"}``, as
    ``--set`` gives them) replaces the values of the file's named parameters
    (:mod:`kinacc.input.parameters`).

    The first stage of the pipeline: :func:`kinacc.input.catalog.resolve` finds the file,
    :func:`kinacc.input.loader.load` builds the model from it, and a linkage drawn in the
    ``pairs:`` form is checked to close in its drawing
    (:func:`kinacc.solve.position.check_reference_closure`).

    Returns
    -------
    linkage : Linkage
    motion : Motion

    Raises
    ------
    InputError
        An unknown name, an unreadable file, anything wrong in it (with file, line and key).
    """
    from .input.catalog import motion_source, resolve
    from .input.source import read_document

    motion_file, urdf = motion_source(source, motion)
    path = resolve(motion_file) if urdf is None else motion_file
    return from_document(read_document(path), given, urdf)


def from_document(root, given=None, urdf: str | None = None):
    """:func:`load` of a parsed linkage file (:func:`kinacc.input.source.read_document`): the
    model built with the ``given`` parameter values (and, for a ``--motion`` file, the
    ``urdf`` robot), a ``pairs:`` drawing checked to close."""
    from .input import loader

    linkage, motion = loader.build(root, urdf, given)
    if linkage.reference is not None:
        check_reference_closure(linkage, linkage.reference)
    return linkage, motion


def problem_for(linkage: Linkage, motion: Motion) -> Problem:
    """The equations that ``motion`` poses for ``linkage``, with its idle freedoms held
    (:mod:`kinacc.solve.idle`: the problem's linkage then has the holding joints' charts)."""
    task = motion.pose.task if motion.pose is not None else False
    if linkage.joints:
        from .solve.idle import idle_freedoms

        linkage, idle = idle_freedoms(linkage)
        return Problem.build(linkage, motion.inputs.keys(), task, idle)
    return Problem.build(linkage, motion.inputs.keys(), task)


def start_configuration(problem: Problem, branch: Branch, prescribed_start, tol=DEFAULT):
    """The configuration at the first instant on the chosen branch.

    With ``branch.near`` (pair index → value) only, Newton starts there (pairs it does not
    name start at 0) — no enumeration needed. Otherwise every solution is enumerated and the
    one ``branch`` names is taken (:func:`kinacc.solve.branch.select`).
    """
    if branch.near and branch.index is None and branch.name is None:
        return solve_start(problem, near_guess(problem.linkage, branch), prescribed_start, tol)
    from .solve.branch import enumerate_solutions, select

    solutions = enumerate_solutions(problem, prescribed_start, tol)
    try:
        return select(problem, solutions, branch).q
    except AnalysisError as error:
        raise AnalysisError(error.args[0], t=float(prescribed_start.t[0])) from None


def near_guess(linkage: Linkage, branch: Branch) -> np.ndarray:
    """The configuration ``branch.near`` names (pair index → value), 0 for the other pairs:
    where Newton starts, shape (n,)."""
    guess = np.zeros(len(linkage.pairs))
    for index, value in branch.near.items():
        guess[index] = value
    return guess


def checked_start(problem: Problem, motion: Motion, branch: Branch, prescribed_start, tol=DEFAULT,
                  counted: bool = False):
    """:func:`start_configuration`, then the mobility check there (:mod:`kinacc.solve.mobility`);
    a start that cannot be assembled is explained (wrong inputs → InputError, else the instant
    and the input values). ``counted``: the inputs' count is already checked."""
    from .solve.mobility import check_count, unassembled

    guess = near_guess(problem.linkage, branch)
    if not counted:
        check_count(problem, prescribed_start, guess, motion, tol)
    try:
        q0 = start_configuration(problem, branch, prescribed_start, tol)
    except AnalysisError as error:
        unassembled(problem, prescribed_start, guess, error, motion, tol)
    return checked_at(problem, q0, prescribed_start, motion, guess, tol)


def checked_at(problem: Problem, q0, prescribed, motion=None, guess=None, tol=DEFAULT):
    """The mobility check at an assembled configuration ``q0``
    (:func:`kinacc.solve.mobility.check_mobility`); with S joints, in their charts centred
    there (after a Newton polish in them), so that a start at a chart's gimbal lock is not
    taken for a singular configuration. Returns ``q0`` (polished)."""
    from .solve.chart import centred, movable, to_chart
    from .solve.mobility import check_mobility

    here, q_local = centred(problem, q0)
    if here is problem:
        check_mobility(problem, q0, prescribed, motion, guess, tol)
        return q0
    polished = newton_polish(here, q_local, prescribed, tol)
    check_mobility(here, polished, prescribed, motion, guess, tol)
    joints = movable(problem.linkage, problem.held)
    return to_chart(here.linkage, problem.linkage, polished[None, :], q0, joints)[0]


def newton_polish(problem: Problem, q, prescribed, tol=DEFAULT):
    """``q`` after Newton (:func:`kinacc.solve.position.newton`) from it, if that converges."""
    from .solve.position import newton

    result = newton(problem, q, prescribed, tol)
    return result.q if result.converged else np.asarray(q, dtype=float)


def analyse(linkage: Linkage, motion: Motion, at=None, intervals: int | None = None,
            branch: Branch | None = None, tol: Tolerances = DEFAULT, progress=None,
            allow_branch_switch: bool = False) -> Result:
    """Full kinematic analysis.

    Parameters
    ----------
    linkage : Linkage
    motion : Motion
    at : sequence of float, optional
        Instants to report (computed exactly, on or off the grid). Default: every grid instant.
    intervals : int, optional
        Overrides the motion's number of grid intervals.
    branch : Branch, optional
        Overrides the file's branch (``--branch``).
    progress : callable, optional
        ``progress(done, total)``, called as the branch is followed (:func:`follow`).
    allow_branch_switch : bool
        Wrist-partitioned arms: where the motion passes from the branch to another (through a
        singular configuration), continue and report it in ``Result.branch_switches`` instead
        of stopping (:mod:`kinacc.solve.tracking`).

    Returns
    -------
    Result

    Raises
    ------
    InputError
        An instant outside the motion's time range.
    AnalysisError
        The linkage cannot be assembled or followed, or a configuration is singular.
    """
    return concatenate(analyse_chunks(linkage, motion, at, intervals, branch, tol, progress=progress,
                                      allow_branch_switch=allow_branch_switch))


def branches(linkage: Linkage, motion: Motion, at=None) -> dict:
    """Every solution of the position equations at instant ``at`` (default: the motion's
    start), and which of them the file's branch, followed from the start, is in there
    (``kinacc branches``).

    Returns
    -------
    dict
        ``{"linkage", "t", "complete", "method", "selected", "pairs", "solutions": [{"index",
        "name", "positions", "condition_number"}]}``; ``selected`` is an index or None.
    """
    t = motion.grid.start if at is None else float(at)
    if not motion.grid.contains(t):
        raise InputError(f"--at {t:g} is outside the motion's time range "
                         f"[{motion.grid.start:g}, {motion.grid.stop:g}] s")
    from .solve.branch import enumerate_solutions, selected_index
    from .solve.mobility import check_count, unassembled

    problem = problem_for(linkage, motion)
    here = prescribe(problem, motion, [t])
    guess = near_guess(linkage, motion.branch)
    check_count(problem, here, guess, motion)
    from .solve.decompose import independent_legs

    legs = independent_legs(problem, smallest=0)
    if legs is not None:
        return _leg_branches(linkage, motion, problem, legs, t)
    solutions = enumerate_solutions(problem, here)
    if not solutions.items and linkage.is_closed:
        unassembled(problem, here, guess, AnalysisError("no solution", t=t), motion)
    if solutions.items:
        checked_at(problem, solutions.items[0].q, here, motion, guess)
    selected, note = None, None
    try:
        followed = analyse(linkage, motion, at=[t])
        selected = selected_index(problem, solutions, followed.q[0])
    except AnalysisError as error:
        note = f"the file's branch cannot be followed to t = {t:g}: {error.message}"
    solved = problem.linkage
    held = set(problem.held)
    return {
        "linkage": linkage.name,
        "t": t,
        "complete": solutions.complete,
        "method": solutions.method,
        "selected": selected,
        "note": note,
        "pairs": [name for name, *_ in solved.rows],
        "driven": [name for name, _, comps, joint in solved.rows
                   if comps[0] in problem.known and comps[0] not in held
                   and (joint is None or joint.kind == "C")],
        "solutions": [{"index": k, "name": s.name, "positions": listed_positions(solved, s.q),
                       "condition_number": float(s.condition)}
                      for k, s in enumerate(solutions.items)],
        **({"idle_freedoms": [f.as_dict(solved) for f in problem.idle]} if problem.idle else {}),
    }


def _leg_branches(linkage: Linkage, motion: Motion, problem: Problem, legs, t: float) -> dict:
    """:func:`branches` of a parallel mechanism's inverse task (:mod:`kinacc.solve.decompose`):
    the solutions of each leg, its own serial arm on the prescribed pose; the assemblies of the
    whole are every combination of them (``assemblies``). ``solutions`` is empty: the legs'
    lists say it all (no forward kinematics is asked)."""
    from .solve.branch import enumerate_solutions, selected_index

    selected_q, note = None, None
    try:
        selected_q = analyse(linkage, motion, at=[t]).q[0]
    except AnalysisError as error:
        note = f"the file's branch cannot be followed to t = {t:g}: {error.message}"
    listed, assemblies, complete = [], 1, True
    for k, leg in enumerate(legs, 1):
        here = leg.motion(motion)
        solutions = enumerate_solutions(leg.problem, prescribe(leg.problem, here, [t]))
        assemblies *= len(solutions.items)
        complete = complete and solutions.complete
        sub = leg.problem.linkage
        listed.append({
            "leg": k,
            "pairs": [name for name, *_ in sub.rows],
            "method": solutions.method,
            "complete": solutions.complete,
            "selected": (None if selected_q is None else
                         selected_index(leg.problem, solutions, selected_q[list(leg.pairs)])),
            "solutions": [{"index": i, "name": s.name, "positions": listed_positions(sub, s.q),
                           "condition_number": float(s.condition)}
                          for i, s in enumerate(solutions.items)],
        })
    solved = problem.linkage
    held = set(problem.held)
    return {
        "linkage": linkage.name, "t": t, "complete": complete,
        "method": f"leg by leg: {len(legs)} legs, each a serial arm on the prescribed pose",
        "selected": None, "note": note,
        "pairs": [name for name, *_ in solved.rows],
        "driven": [name for name, _, comps, joint in solved.rows
                   if comps[0] in problem.known and comps[0] not in held
                   and (joint is None or joint.kind == "C")],
        "solutions": [], "legs": listed, "assemblies": assemblies,
    }


def listed_positions(linkage: Linkage, q) -> list:
    """The values of a configuration ``q`` (n,) per row of :attr:`Linkage.rows`: a pair's
    variable, an S or U joint's rotation angle from the drawing (rad, in [0, π])."""
    out = []
    for _, _, comps, joint in linkage.rows:
        if joint is None or joint.kind == "C":
            out.append(float(q[comps[0]]))
        else:
            from .geometry.transform import rotation_vector
            from .solve.chart import joint_transform

            R = joint_transform(linkage, joint, np.asarray(q, dtype=float)[None, :])[0, :3, :3]
            out.append(float(np.linalg.norm(rotation_vector(R))))
    return out


class Pieces:
    """The consecutive Results of :func:`analyse_chunks` (an iterator) and how many samples
    they hold in all (``samples``), so that they can be joined as they come."""

    def __init__(self, pieces, samples: int):
        self._pieces = iter(pieces)
        self.samples = samples

    def __iter__(self):
        return self

    def __next__(self) -> "Result":
        return next(self._pieces)


def analyse_chunks(linkage: Linkage, motion: Motion, at=None, intervals: int | None = None,
                   branch: Branch | None = None, tol: Tolerances = DEFAULT,
                   chunk: int | None = None, progress=None, allow_branch_switch: bool = False):
    """:func:`analyse` in pieces: the same samples, as consecutive Results of at most ``chunk``
    (default :data:`CHUNK`).

    The position stage runs, and raises its errors, before this returns; the rates stage of
    each piece runs as the piece is taken from the iterator (and may raise
    :class:`AnalysisError` there). Every piece carries the branch switches of the whole run.

    Returns
    -------
    Pieces
        An iterator of Result.
    """
    chunk = chunk or CHUNK
    problem = problem_for(linkage, motion)
    with numerical_failures(motion.grid.start, "following the motion from here"):
        report_t, report_q, switches = positions(problem, motion, at, intervals, branch, tol,
                                                 chunk, progress, allow_branch_switch)

    def piece(i):
        with numerical_failures(report_t[i]):
            result = rates(problem, motion, report_t[i:i + chunk], report_q[i:i + chunk], tol)
        return replace(finite(result), branch_switches=switches)

    return Pieces((piece(i) for i in range(0, len(report_t), chunk)), len(report_t))


def finite(result: Result) -> Result:
    """``result`` if every reported number is finite, else an :class:`AnalysisError` at the
    first instant that is not (numbers so large in the file that the arithmetic overflows)."""
    for name, what in (("q", "position"), ("qd", "velocity"), ("qdd", "acceleration"),
                       ("adams", "Adams-style acceleration"), ("screws", "pair axis")):
        values = getattr(result, name)
        bad = ~np.isfinite(values.reshape(len(values), -1)).all(axis=1)
        if bad.any():
            raise AnalysisError(f"the {what} is not a finite number (are the file's numbers too "
                                "large?)", t=float(result.t[int(np.argmax(bad))]))
    return result


class numerical_failures:
    """Turn a failure of a numpy linear-algebra routine (which happens only on non-finite
    numbers: overflowing dimensions or motions) into an :class:`AnalysisError`."""

    def __init__(self, t=None, where: str = ""):
        self.t = None if t is None else float(t)
        self.where = f" {where}" if where else ""

    def __enter__(self):
        return self

    def __exit__(self, kind, error, traceback):
        if kind is not None and issubclass(kind, np.linalg.LinAlgError):
            raise AnalysisError(f"numerical failure{self.where} ({error}): the equations hold "
                                "non-finite numbers — are the linkage's dimensions and the "
                                "motion sensible?", t=self.t) from None
        return False


def positions(problem: Problem, motion: Motion, at=None, intervals: int | None = None,
              branch: Branch | None = None, tol: Tolerances = DEFAULT, chunk: int | None = None,
              progress=None, allow_branch_switch: bool = False):
    """The position stage: the reported instants and the configurations there.

    Returns
    -------
    t : ndarray, shape (N,)
    Q : ndarray, shape (N, n)
    switches : tuple of kinacc.solve.tracking.BranchSwitch
    """
    grid = motion.grid if intervals is None else TimeGrid(motion.grid.start, motion.grid.stop, intervals)
    branch = branch or motion.branch
    times = grid.times()
    if at is not None:
        at = np.asarray(sorted(set(float(x) for x in at)), dtype=float)
        outside = [x for x in at if not grid.contains(x)]
        if outside:
            raise InputError(f"--at {outside[0]:g} is outside the motion's time range "
                             f"[{grid.start:g}, {grid.stop:g}] s", key="motion.time")
        # follow the branch along the grid only as far as the last requested instant
        last = int(np.searchsorted(times, at[-1], side="right"))
        check_motion(motion, grid.start, float(at[-1]), times)
        times = times[:max(last, 1)]
    else:
        check_motion(motion, grid.start, grid.stop, times)
    from .solve.tracking import follow_wrist

    # wrist-partitioned arms: every inverse solution in closed form, the branch matched along
    tracked = follow_wrist(problem, motion, times, at, branch, tol, allow_branch_switch,
                           chunk or CHUNK)
    if tracked is not None:
        return tracked
    from .solve.chart import movable
    from .solve.decompose import independent_legs

    legs = independent_legs(problem) if not allow_branch_switch else None
    if legs is not None and any(leg.branch(branch) is None for leg in legs):
        legs = None     # a branch by index or name: the whole linkage's
    if legs is not None or movable(problem.linkage, problem.held):
        # parallel legs, S joints: the reported instants are followed among the grid's (so
        # that none is continued from a far sample, in a far chart)
        if at is not None:
            times = np.union1d(times, at)
        if legs is not None:
            Q = _follow_legs(problem, legs, motion, times, branch, tol)
        else:
            Q = _follow_charted(problem, motion, times, branch, tol, progress)
        if at is None:
            return times, Q, ()
        return at, Q[np.searchsorted(times, at)], ()
    # the batched continuation's last bits depend on where its pieces start (its predictors
    # do), so its pieces are always CHUNK long: a smaller ``chunk`` changes only the rates'
    Q = _follow_in_chunks(problem, motion, times, branch, tol, CHUNK, progress)
    if at is None:
        return times, Q, ()
    return at, _continue_to(problem, motion, times, Q, at, tol), ()


def _follow_in_chunks(problem, motion, times, branch, tol, chunk, progress=None):
    """:func:`kinacc.solve.batch.follow` along ``times``, the motion evaluated ``chunk`` instants
    at a time; each piece starts from the last solution of the one before (and its rates,
    recomputed: the per-sample path's computation is the same as in one piece)."""
    Q = np.empty((len(times), len(problem.linkage.pairs)))
    q = None
    total = max(len(times) - 1, 1)
    for start in range(0, max(len(times) - 1, 1), chunk):
        piece = times[start:start + chunk + 1]
        prescribed = prescribe(problem, motion, piece)
        if q is None:
            q = checked_start(problem, motion, branch, prescribed.row(0), tol)
        report = None
        if progress is not None:
            def report(done, _total, offset=start):
                progress(offset + done, total)
        Q[start:start + len(piece)] = follow(problem, motion, prescribed, q, tol, progress=report)
        q = Q[start + len(piece) - 1]
    return Q


def _follow_legs(problem, legs, motion, times, branch, tol):
    """A parallel mechanism's inverse task, one serial arm per leg (:mod:`kinacc.solve.decompose`):
    the whole linkage assembled at the start (its checks and messages), each leg then followed
    from there, shape (N, n)."""
    start = prescribe(problem, motion, times[:1])
    _count_legs(problem, legs, motion, branch, start, tol)
    q0 = checked_start(problem, motion, branch, start, tol, counted=True)
    Q = np.empty((len(times), len(problem.linkage.pairs)))
    # a leg's residual is weighted by its own (shorter) length scale: converged to a tenth
    # of the tolerance, the whole linkage's residual stays as small as when solved whole
    tight = replace(tol, position=0.1 * tol.position)
    for leg in legs:
        here = leg.motion(motion)
        near = Branch(near={k: float(q0[i]) for k, i in enumerate(leg.pairs)})
        Q[:, list(leg.pairs)] = _follow(leg.problem, here, times, near, tight)
    return Q


def _count_legs(problem, legs, motion, branch, start, tol):
    """The inputs' count, leg by leg (each a serial arm's task: cheap); where a leg's is wrong,
    the whole linkage's count (:func:`kinacc.solve.mobility.check_count`) gives the error, in
    the whole linkage's terms."""
    from .core.errors import InputError
    from .solve.mobility import check_count

    try:
        for leg in legs:
            here = leg.motion(motion)
            check_count(leg.problem, prescribe(leg.problem, here, start.t), np.zeros(len(leg.pairs)),
                        here, tol)
    except InputError:
        check_count(problem, start, near_guess(problem.linkage, branch), motion, tol)
        raise


def _follow(problem, motion, times, branch, tol, progress=None):
    """The branch followed along ``times`` from its checked start: in windows of re-centred
    charts with S joints (:func:`_follow_charted`), else in pieces (:func:`_follow_in_chunks`)."""
    from .solve.chart import movable

    if movable(problem.linkage, problem.held):
        return _follow_charted(problem, motion, times, branch, tol, progress)
    return _follow_in_chunks(problem, motion, times, branch, tol, CHUNK, progress)


#: Windows of :func:`_follow_charted`: the shortest after a re-charting (a window then spans
#: twice the intervals the last one needed, at least this many; the first spans the grid).
FIRST_WINDOW = 16


def _follow_charted(problem, motion, times, branch, tol, progress=None):
    """:func:`kinacc.solve.batch.follow` along ``times`` for a linkage with S joints, in
    windows (:mod:`kinacc.solve.chart`): each window is followed in charts centred at its
    first sample and ends where a joint's middle angle passes ``chart.RECHART``; its
    solutions are stored in the file's charts. The first window spans the grid (one batched
    continuation, as for a linkage without S joints, where no joint turns that far); after a
    re-charting a window spans twice what the last one used, and it shrinks where it fails (a real failure is then raised by the per-sample path of a
    window of two samples, at its instant)."""
    from .solve.chart import RECHART, movable, recharted, to_chart

    linkage = problem.linkage
    joints = movable(linkage, problem.held)
    middles = [joint.components[1] for joint in joints]
    N = len(times)
    Q = np.empty((N, len(linkage.pairs)))
    Q[0] = checked_start(problem, motion, branch, prescribe(problem, motion, times[:1]), tol)
    j, window = 0, CHUNK
    while j < N - 1:
        local, q_local = recharted(linkage, Q[j], joints)
        here = problem.with_linkage(local)
        stop = min(N - 1, j + window)
        try:
            W = follow(here, motion, prescribe(here, motion, times[j:stop + 1]), q_local, tol)
        except AnalysisError:
            if window <= 2:
                raise
            window = max(2, window // 4)
            continue
        turned = np.flatnonzero(np.max(np.abs(W[1:, middles]), axis=1) > RECHART)
        k = int(turned[0]) + 1 if turned.size else len(W) - 1
        Q[j + 1:j + k + 1] = to_chart(local, linkage, W[1:k + 1], Q[j], joints)
        window = min(CHUNK, 2 * window if k == len(W) - 1 else max(FIRST_WINDOW, 2 * k))
        j += k
        if progress is not None:
            progress(j, N - 1)
    return Q


#: The arrays a Result stores (the rest is derived from them).
STORED = ("t", "q", "qd", "qdd", "screws", "adams")


def concatenate(results) -> Result:
    """One :class:`Result` from consecutive pieces (:func:`analyse_chunks`).

    With :class:`Pieces`, whose total is known, each piece is copied into the joined arrays
    as it comes and then dropped: the next piece reuses its memory, where holding every piece
    until the end made each one fresh memory (several times slower at 100,000 samples).
    """
    results = iter(results)
    first = next(results)
    total = getattr(results, "samples", None)
    if total == len(first.t):
        return first
    if total is None:
        pieces = [first, *results]
        if len(pieces) == 1:
            return first
        joined = {name: np.concatenate([getattr(r, name) for r in pieces]) for name in STORED}
    else:
        joined = {name: np.empty((total,) + getattr(first, name).shape[1:]) for name in STORED}
        done = 0
        for piece in chain((first,), results):
            for name in STORED:
                joined[name][done:done + len(piece.t)] = getattr(piece, name)
            done += len(piece.t)
    return Result(first.problem, first.motion, branch_switches=first.branch_switches, **joined)


def _continue_to(problem, motion, grid_t, Q, at, tol):
    """Solutions at instants ``at``, each continued from the grid sample at or before it
    (:func:`kinacc.solve.batch.continue_to`: all at once, as the per-sample step would)."""
    return continue_to(problem, motion, grid_t, Q, at, tol)


def rates(problem: Problem, motion: Motion, t, Q, tol: Tolerances = DEFAULT) -> Result:
    """Velocity, acceleration and Adams-style stages at solved configurations, batched.

    ``J_u ω_u = V − J_in ω_in`` and ``J_u α_u = A_R − L − J_in α_in`` (``theory.md``); then
    ``α#`` per pair from the parent links' angular velocities. The links' full states
    (:func:`link_states`), the condition numbers and the closure residuals are derived when
    the Result is asked for them.
    """
    linkage = problem.linkage
    t = np.asarray(t, dtype=float)
    if linkage.is_closed and problem.constraints[0].kind == "end_effector":
        from .solve.decompose import independent_legs

        legs = independent_legs(problem)
        if legs is not None:
            return _rates_by_legs(problem, legs, motion, t, Q, tol)
    prescribed = prescribe(problem, motion, t)
    Q = np.array(Q, dtype=float)
    Q[:, list(problem.known)] = prescribed.q
    screws = screws_at(linkage, Q)
    if linkage.joints:
        from .solve.chart import local_screws, movable
        from .solve.kinematics import link_poses

        joints = movable(linkage, problem.held)
        if joints:   # S joints' rates in charts centred at each instant (never singular)
            screws = local_screws(linkage, link_poses(linkage, Q), screws, joints)
    frame = problem.task_frame(Q)
    J = problem.jacobian(screws, frame)
    known, unknown = list(problem.known), list(problem.unknown)

    def driven_terms(rates):     # J_in ω_in (or J_in α_in), moved to the right-hand side
        return np.einsum("nij,nj->ni", J[:, :, known], rates) if known else 0.0

    qd = np.zeros_like(Q)
    qd[:, known] = prescribed.qd
    rhs = prescribed.V - driven_terms(prescribed.qd)
    system = RateSystem(problem, J, tol)
    velocity = system.solve(rhs, what="velocity", times=t)
    qd[:, unknown] = velocity.x

    qdd = np.zeros_like(Q)
    qdd[:, known] = prescribed.qdd
    rhs = prescribed.A - problem.lie_screws(screws, qd, frame) - driven_terms(prescribed.qdd)
    rate = np.max(np.abs(qd) / problem.column_weights(), axis=-1, initial=0.0)   # Ω, rad/s
    acceleration = system.solve(rhs, what="acceleration", times=t, floor=rate ** 2)
    qdd[:, unknown] = acceleration.x

    angular = screws[..., :3]
    rate_axes = qd[..., None] * angular                              # ω s of every pair
    sharp = adams_style(qdd, qd, angular, parent_paths(linkage) @ rate_axes, rate_axes)
    return Result(problem, motion, t, Q, qd, qdd, screws, sharp)


def _rates_by_legs(problem: Problem, legs, motion: Motion, t, Q, tol=DEFAULT) -> Result:
    """:func:`rates` of a parallel mechanism's inverse task, leg by leg
    (:mod:`kinacc.solve.decompose`: each leg's pose equations are the loops' and the task's,
    rearranged), then ``α#`` from the whole linkage's parent links."""
    N, n = len(t), len(problem.linkage.pairs)
    Q = np.array(Q, dtype=float)
    qd, qdd, screws = np.empty((N, n)), np.empty((N, n)), np.empty((N, n, 6))
    for leg in legs:
        part = rates(leg.problem, leg.motion(motion), t, Q[:, list(leg.pairs)], tol)
        columns = list(leg.pairs)
        Q[:, columns], qd[:, columns], qdd[:, columns] = part.q, part.qd, part.qdd
        screws[:, columns] = part.screws
    angular = screws[..., :3]
    rate_axes = qd[..., None] * angular
    sharp = adams_style(qdd, qd, angular, parent_paths(problem.linkage) @ rate_axes, rate_axes)
    return Result(problem, motion, t, Q, qd, qdd, screws, sharp)


def parent_paths(linkage: Linkage) -> np.ndarray:
    """``P[j, i] = σ`` if the tree path from the fixed link to the parent link of pair j
    crosses pair i (in the sense σ), else 0; shape (n, n). With it the parent links' angular
    velocities are one product, ``Ω_parent = P (ω s)`` — the angular part of
    ``V_end = V_start + σ ω $`` summed along the tree — all that ``α#`` needs of the links."""
    n = len(linkage.pairs)
    path = {linkage.fixed: np.zeros(n)}
    for step in linkage.tree_steps:
        pair = linkage.pairs[step.pair]
        start, end = (pair.parent, pair.child) if step.sign > 0 else (pair.child, pair.parent)
        path[end] = path[start].copy()
        path[end][step.pair] += step.sign
    return np.array([path[pair.parent] for pair in linkage.pairs])


def link_states(linkage: Linkage, screws, qd, qdd):
    """Absolute velocity and reduced acceleration states of every link along the tree.

    ``V_end = V_start + σ ω $``; ``A_end = A_start + σ α $ + [V_start, σ ω $]``.

    Returns
    -------
    twists, accelerations : dict of str → ndarray, shape (N, 6)
    """
    N = screws.shape[0]
    twists = {linkage.fixed: np.zeros((N, 6))}
    accelerations = {linkage.fixed: np.zeros((N, 6))}
    for step in linkage.tree_steps:
        pair = linkage.pairs[step.pair]
        start, end = (pair.parent, pair.child) if step.sign > 0 else (pair.child, pair.parent)
        rate_screw = step.sign * qd[:, step.pair, None] * screws[:, step.pair]
        twists[end] = twists[start] + rate_screw
        accelerations[end] = (accelerations[start] + step.sign * qdd[:, step.pair, None] * screws[:, step.pair]
                              + lie_product(twists[start], rate_screw))
    return twists, accelerations
