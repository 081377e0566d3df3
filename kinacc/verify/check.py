"""Double-check an analysis by independent routes (``kinacc check``).

Computer results must be double-checked. :func:`verify` runs the analysis and then checks it
against routes that share as little as possible with the solver:

* **residual** — the weighted pose / loop-closure error of every solved configuration
  (``Result.residual``), on the grid and at every off-grid instant the checks solve;
* **velocity** — the pair rates against central differences of the solved positions;
* **acceleration** — the relative pair accelerations against central differences of the
  solved rates;
* **link angular velocity** — every link's absolute angular velocity from the link states
  against ``Ω = vee(Ṙ Rᵀ)``, with ``R`` the link orientation from forward kinematics
  (:func:`kinacc.solve.kinematics.link_poses`: products of rigid transforms, no screw algebra) and
  ``Ṙ`` its finite-difference derivative;
* **Adams-style vector** — ``α#`` of every pair against ``α_child^abs − α_parent^abs`` with
  ``α^abs = d/dt vee(Ṙ Rᵀ) = vee(skew(R̈ Rᵀ))`` (since ``d/dt (Ṙ Rᵀ) = R̈ Rᵀ + Ṙ Ṙᵀ`` and
  ``Ṙ Ṙᵀ = −[Ω]²`` is symmetric);
* the identities of ``theory.md``: ``E ⟂ s``, the axial component of ``α#`` is ``α``, and
  ``E = 0`` for pairs on the fixed link.

Finite differences use the stencil ``c + {−2h, −h, 0, h, 2h}`` around each checked instant
``c``, solved exactly by ``analyse(..., at=...)`` (continued from the grid, not interpolated),
and Richardson extrapolation of two central differences:

    D₁(s) = (f(c+s) − f(c−s)) / 2s,          f'  ≈ (4 D₁(h) − D₁(2h)) / 3,   error h⁴ f⁽⁵⁾ / 30
    D₂(s) = (f(c+s) − 2f(c) + f(c−s)) / s²,  f'' ≈ (4 D₂(h) − D₂(2h)) / 3,   error h⁴ f⁽⁶⁾ / 90

The step is chosen from the motion's **time scale** ``τ = min(T, S_v / S_a, 1 / S_ω)`` — the
duration, the ratio of the largest pair rate to the largest pair acceleration, and the inverse
of the largest angular rate (positions enter through sines and cosines of angles) — as
``h = STEP_FRACTION · τ``. Each tolerance is the sum of a truncation bound and a rounding
bound, times :data:`SAFETY` (see :func:`fd_bounds`). Every error is dimensionless: divided
by the largest value of the quantity over the motion (stated in each :class:`Check`).
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import Result, analyse, analyse_chunks, problem_for
from ..core.errors import AnalysisError
from ..core.record import frozen
from ..model.linkage import Linkage
from ..model.motion import Motion
from ..solve.kinematics import link_poses
from ..solve.tolerances import DEFAULT, Tolerances

#: h = STEP_FRACTION · τ. With the Richardson remainders h⁴ f⁽⁵⁾/30 and h⁴ f⁽⁶⁾/90 and the
#: derivatives growing by GROWTH/τ per order, the truncation error is below
#: (GROWTH·h/τ)⁴/30 ≈ 1e-7 relative; the rounding of first differences, 1.5 ε/h with positions
#: solved to ε ≈ 1e-12, stays below 1e-8 relative, that of second differences, 5.7 ε/h², below
#: 1e-6. Measured on the shipped linkages: largest errors 2e-8 (first derivatives) and 1e-8
#: (Adams-style route), 50 to 3000 times below their tolerances.
STEP_FRACTION = 1e-2
#: Allowed growth of each further time derivative beyond 1/τ (τ estimates the fundamental
#: frequency only; harmonics make higher derivatives grow faster). The spherical four-bar's
#: accelerations need about 3.
GROWTH = 4.0
#: Factor between the estimated error bound and the tolerance (the bounds are estimates).
SAFETY = 10.0
#: Newton stops below ``Tolerances.position``; recomputing the residual at the reported
#: configuration (batched, in another order) changes it by a few ulps of the unit-scale
#: quantities, ~1e-15. Ten times the stopping threshold flags any configuration that is not
#: a converged Newton solution.
RESIDUAL_FACTOR = 10.0
#: Identities of theory.md hold in exact arithmetic; in double precision they hold to a few
#: hundred ulps of the magnitudes involved (unit axes, a cross product, a sum).
IDENTITY = 1e-12
#: Finite differences are taken around at most this many evenly spread grid instants
#: (five solves each; the residual and the identities are checked at every grid instant).
DEFAULT_SAMPLES = 100
#: Rounding unit of double precision.
EPS = float(np.finfo(float).eps)


@frozen
class Check:
    """One check: the largest error over the motion, where it occurs and whether it passes.

    Attributes
    ----------
    name : str
        Short identifier (``"velocity"``, ``"adams_vector"``, …), stable for scripts.
    title : str
        What is compared with what, for people.
    error : float
        Largest error over the checked instants, dimensionless (see ``relative_to``).
    tolerance : float
    t : float or None
        Instant of the largest error.
    where : str or None
        Pair or link of the largest error.
    relative_to : str
        What the error is divided by (empty for the residual, already dimensionless).
    detail : str
        Why a check could not be run (the analysis failed), otherwise empty.
    """

    name: str
    title: str
    error: float
    tolerance: float
    t: float | None = None
    where: str | None = None
    relative_to: str = ""
    detail: str = ""

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.error) and self.error <= self.tolerance)


@frozen
class Steps:
    """How the finite differences were taken.

    Attributes
    ----------
    time_scale : float
        τ (s), see the module docstring.
    h : float
        Step (s); the stencil is ``c + {−2h, −h, 0, h, 2h}``.
    centers : int
        Number of instants the finite differences are taken around.
    grid : int
        Number of grid instants (the residual and the identities are checked at each).
    """

    time_scale: float
    h: float
    centers: int
    grid: int


@frozen
class Verification:
    """What :func:`verify` found: the checks in a fixed order and the steps it used."""

    linkage: str
    checks: tuple
    steps: Steps | None = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failed(self) -> tuple:
        return tuple(c for c in self.checks if not c.passed)


# --------------------------------------------------------------------------- entry point
def verify(linkage: Linkage, motion: Motion, intervals: int | None = None,
           samples: int = DEFAULT_SAMPLES, tol: Tolerances = DEFAULT, progress=None,
           chunk: int | None = None, branch=None) -> Verification:
    """Run the analysis and check it by the independent routes of the module docstring.

    The grid is analysed piece by piece (:func:`kinacc.analysis.analyse_chunks`) and only what
    the checks need of it is kept (:class:`GridStatistics`): beyond the position stage,
    memory does not grow with the grid. The finite differences solve 5 instants around each
    of at most ``samples`` centres.

    Parameters
    ----------
    linkage, motion
        As loaded.
    intervals : int, optional
        Overrides the motion's number of grid intervals.
    samples : int
        Largest number of grid instants the finite differences are taken around.
    progress : callable, optional
        ``progress(done, total)`` as the branch is followed along the grid.
    chunk : int, optional
        Samples per piece of the grid (default :data:`kinacc.analysis.CHUNK`).
    branch : Branch, optional
        Overrides the file's branch (``--branch``).

    Returns
    -------
    Verification
        If the analysis itself fails, a single failed check ``analysis`` naming the instant and
        the reason (an analysis that cannot be done has failed its check).
    """
    problem = problem_for(linkage, motion)
    try:
        pieces = analyse_chunks(linkage, motion, intervals=intervals, tol=tol, chunk=chunk,
                                progress=progress, branch=branch)
        grid = GridStatistics(pieces.samples, problem.column_weights(), samples)
        for piece in pieces:
            grid.add(piece)
    except AnalysisError as error:
        return Verification(linkage.name, (_analysis_failed("analysis", "position analysis along "
                                                            "the grid", error),))
    steps, centers = grid.plan()
    at = (centers[:, None] + steps.h * OFFSETS[None, :]).ravel()
    try:
        stencil = analyse(linkage, motion, at=at, intervals=intervals, tol=tol, branch=branch)
    except AnalysisError as error:
        return Verification(linkage.name, (
            grid.residual_check(None, tol),
            _analysis_failed("off_grid", "analysis at the off-grid instants t ± h, t ± 2h", error),
        ) + tuple(grid.identity_checks()), steps)
    index = np.searchsorted(stencil.t, at)
    shape = (len(centers), len(OFFSETS))
    picks = index.reshape(shape)
    noise = accuracy(grid.residual, stencil, problem)
    checks = [grid.residual_check(stencil, tol)]
    skip = _recharted(problem)
    checks += rate_checks(stencil, picks, steps, noise, problem.column_weights(), skip)
    checks += rotation_checks(stencil, picks, steps, noise, skip)
    if stencil.linkage.joints:
        checks += joint_checks(stencil, picks, steps, noise)
    checks += grid.identity_checks()
    return Verification(linkage.name, tuple(checks), steps)


class GridStatistics:
    """What :func:`verify` needs of the whole grid, gathered piece by piece: the maxima of
    :func:`time_scale`, the instants :func:`plan` centres the differences on, the largest
    residual (:func:`residual_check`) and the largest errors of :func:`identity_checks` —
    each the same number as from the pieces joined (maxima of maxima, first instants on ties).

    Parameters
    ----------
    total : int
        Samples of the grid.
    weights : ndarray, shape (n,)
        Column weights (:func:`time_scale`).
    samples : int
        Largest number of centres (:func:`plan`).
    """

    def __init__(self, total: int, weights, samples: int = DEFAULT_SAMPLES):
        self.total, self.weights, self.done = total, weights, 0
        self.pick = np.unique(np.round(np.linspace(0, total - 1, min(samples, total))).astype(int))
        self.picked = []
        self.start = self.stop = None
        self.S_v = self.S_a = self.S_w = 0.0
        self.residual, self.residual_t = -math.inf, None
        self.S = self.terms = 0.0
        self.identities = None     # [(value, t, where)] of the three identities, unscaled

    def add(self, piece: Result) -> None:
        N = len(piece.t)
        if N == 0:
            return
        if self.start is None:
            self.start = float(piece.t[0])
        self.stop = float(piece.t[-1])
        inside = self.pick[(self.pick >= self.done) & (self.pick < self.done + N)]
        self.picked.append(piece.t[inside - self.done])
        S_v, S_a, S_w = _rate_maxima(piece, self.weights)
        self.S_v, self.S_a, self.S_w = max(self.S_v, S_v), max(self.S_a, S_a), max(self.S_w, S_w)
        k = int(np.argmax(piece.residual))
        if piece.residual[k] > self.residual:
            self.residual, self.residual_t = float(piece.residual[k]), float(piece.t[k])
        S, terms, raw = _identity_errors(piece)
        self.S, self.terms = max(self.S, S), max(self.terms, terms)
        if self.identities is None:
            self.identities = raw
        else:
            self.identities = [new if new[0] > old[0] else old
                               for old, new in zip(self.identities, raw)]
        self.done += N

    def time_scale(self) -> float:
        """:func:`time_scale` of the grid."""
        duration = self.stop - self.start if self.total > 1 else 1.0
        return _tau(duration, self.S_v, self.S_a, self.S_w)

    def plan(self):
        """:func:`plan` of the grid: ``steps, centers``."""
        tau = self.time_scale()
        h = STEP_FRACTION * tau
        t = np.concatenate(self.picked)
        centers = np.unique(np.clip(t, self.start + 2 * h, self.stop - 2 * h))
        return Steps(tau, h, len(centers), self.total), centers

    def residual_check(self, stencil: Result | None, tol: Tolerances = DEFAULT) -> Check:
        """:func:`residual_check` of the grid and the stencil."""
        r, t = self.residual, self.residual_t
        if stencil is not None:
            k = int(np.argmax(stencil.residual))
            if stencil.residual[k] > r:
                r, t = float(stencil.residual[k]), float(stencil.t[k])
        return _residual(r, t, tol)

    def identity_checks(self) -> list:
        """:func:`identity_checks` of the grid."""
        return _identity_checks(self.S, self.terms, self.identities)


#: Stencil offsets in units of h; the centre is offset 0 (index 2).
OFFSETS = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])


def _analysis_failed(name: str, title: str, error: AnalysisError) -> Check:
    return Check(name, title, math.inf, 0.0, t=error.t, detail=error.args[0])


# --------------------------------------------------------------------------- steps
def time_scale(result: Result, weights) -> float:
    """``τ = min(T, S_v / S_a, 1 / S_ω)`` (module docstring), in s.

    Parameters
    ----------
    weights : ndarray, shape (n,)
        Column weights: prismatic variables divided by the linkage's length scale, so that
        rates of R and P pairs compare.
    """
    duration = float(result.t[-1] - result.t[0]) if len(result.t) > 1 else 1.0
    return _tau(duration, *_rate_maxima(result, weights))


def _rate_maxima(result: Result, weights):
    """``S_v, S_a, S_ω`` of :func:`time_scale` over the samples of ``result``."""
    S_v = float(np.max(np.abs(result.qd / weights), initial=0.0))
    S_a = float(np.max(np.abs(result.qdd / weights), initial=0.0))
    angular = [j for j, p in enumerate(result.linkage.pairs) if p.is_angular]
    omega = [np.max(np.abs(result.qd[:, angular]), initial=0.0)]
    omega += [np.max(np.linalg.norm(V[:, :3], axis=-1), initial=0.0) for V in result.twists.values()]
    return S_v, S_a, float(max(omega))


def _tau(duration: float, S_v: float, S_a: float, S_w: float) -> float:
    tau = duration
    if S_a > 0:
        tau = min(tau, S_v / S_a)
    if S_w > 0:
        tau = min(tau, 1.0 / S_w)
    return tau


def plan(result: Result, motion: Motion, samples: int = DEFAULT_SAMPLES):
    """Step and centres of the finite differences.

    Returns
    -------
    steps : Steps
    centers : ndarray, shape (M,)
        At most ``samples`` grid instants spread evenly over the motion; those within 2h of an
        end are moved inward so that the stencil stays inside the motion.
    """
    weights = problem_for(result.linkage, motion).column_weights()
    tau = time_scale(result, weights)
    start, stop = float(result.t[0]), float(result.t[-1])
    h = STEP_FRACTION * tau
    pick = np.unique(np.round(np.linspace(0, len(result.t) - 1, min(samples, len(result.t)))).astype(int))
    centers = np.unique(np.clip(result.t[pick], start + 2 * h, stop - 2 * h))
    return Steps(tau, h, len(centers), len(result.t)), centers


def accuracy(grid_residual: float, stencil: Result, problem) -> dict:
    """How accurately the differenced quantities are known (absolute, weighted units);
    ``grid_residual`` is the largest residual on the grid.

    * positions: ``ε_q = (largest residual + eps) / σ_min`` — Newton stops with the weighted
      residual below ``Tolerances.position``, and a residual r moves the solution by at most
      ``r / σ_min`` of the weighted Jacobian of the unknown pairs;
    * rates: ``ε_v = S_v · cond · (ε_q + eps)`` — the rates depend on the configuration through
      the screws (relative sensitivity ~1 per radian) and the solve amplifies by cond(J);
    * rotation matrices: ``ε_R = n ε_q + eps`` — each of the n pairs on a link's path from
      the fixed link (the longest such path) moves its orientation by its own error.

    Returns
    -------
    dict with keys ``"q"``, ``"v"``, ``"R"``.
    """
    unknown = list(problem.unknown)
    weights = problem.column_weights()
    q_scale = max(1.0, float(np.max(np.abs(stencil.q / weights), initial=0.0)))
    if unknown and problem.constraints:
        J = problem.jacobian(stencil.screws, problem.task_frame(stencil.q))[:, :, unknown]
        A = J * problem.row_weights()[None, :, None] * weights[unknown][None, None, :]
        sigma_min = float(np.min(np.linalg.svd(A, compute_uv=False)[:, -1]))
        residual = max(float(grid_residual), float(np.max(stencil.residual)))
        eps_q = (residual + EPS * q_scale) / sigma_min if sigma_min > 0 else math.inf
    else:
        eps_q = EPS * q_scale
    S_v = float(np.max(np.abs(stencil.qd / weights), initial=0.0))
    cond = float(np.max(stencil.condition, initial=1.0))
    return {"q": eps_q, "v": S_v * cond * (eps_q + EPS),
            "R": max(len(path) for path in problem.linkage.paths.values()) * eps_q + EPS}


def fd_bounds(steps: Steps, order: int, noise: float, largest: float):
    """Scale and tolerance of a Richardson-extrapolated derivative.

    The tolerance is ``SAFETY · (truncation + rounding / scale)`` with, for the first
    derivative (``order = 1``), truncation ``(GROWTH h/τ)⁴ / 30`` and rounding ``1.5 ε / h``,
    and for the second (``order = 2``) ``(GROWTH h/τ)⁴ / 90`` and ``17 ε / (3 h²)`` — the
    Richardson remainders and the propagated rounding of stencil values known to ``ε``
    (``noise``). Errors are divided by ``scale = max(largest, rounding)``: the largest value
    of the quantity, or the rounding bound where the quantity vanishes (then the check
    compares the absolute error with the rounding bound).

    Returns
    -------
    scale, tolerance : float
    """
    x = GROWTH * steps.h / steps.time_scale
    if order == 1:
        truncation, rounding = x ** 4 / 30.0, 1.5 * noise / steps.h
    else:
        truncation, rounding = x ** 4 / 90.0, 17.0 * noise / (3.0 * steps.h ** 2)
    scale = max(largest, rounding)
    return scale, SAFETY * (truncation + rounding / scale)


def _basis(what: str, largest: float, scale: float, unit: str) -> str:
    text = f"max {what} = {largest:.3g} {unit}"
    if scale > largest:
        text += f" (below the rounding bound {scale:.3g}, used instead)"
    return text


def first_derivative(values, h):
    """Richardson-extrapolated central difference at the stencil centre.

    Parameters
    ----------
    values : ndarray, shape (M, 5, ...)
        At ``c + {−2h, −h, 0, h, 2h}``.

    Returns
    -------
    ndarray, shape (M, ...)
        ``(4 D₁(h) − D₁(2h)) / 3``.
    """
    d_h = (values[:, 3] - values[:, 1]) / (2 * h)
    d_2h = (values[:, 4] - values[:, 0]) / (4 * h)
    return (4 * d_h - d_2h) / 3


def second_derivative(values, h):
    """``(4 D₂(h) − D₂(2h)) / 3`` at the stencil centre, shapes as :func:`first_derivative`."""
    d_h = (values[:, 3] - 2 * values[:, 2] + values[:, 1]) / h ** 2
    d_2h = (values[:, 4] - 2 * values[:, 2] + values[:, 0]) / (4 * h ** 2)
    return (4 * d_h - d_2h) / 3


def _largest(error, scale, t, names):
    """Largest of ``error`` (shape (M, k)) divided by ``scale``, its instant and name."""
    if error.size == 0:
        return 0.0, None, None
    k = np.unravel_index(int(np.argmax(error)), error.shape)
    value = float(error[k])
    relative = value / scale if scale > 0 else (0.0 if value == 0 else math.inf)
    return relative, float(t[k[0]]), names[k[1]]


# --------------------------------------------------------------------------- the checks
def residual_check(result: Result, stencil: Result | None, tol: Tolerances = DEFAULT) -> Check:
    """Largest weighted pose / loop-closure residual, grid and off-grid instants together."""
    t = result.t if stencil is None else np.concatenate([result.t, stencil.t])
    r = result.residual if stencil is None else np.concatenate([result.residual, stencil.residual])
    k = int(np.argmax(r))
    return _residual(float(r[k]), float(t[k]), tol)


def _residual(r: float, t: float, tol: Tolerances) -> Check:
    return Check("residual", "pose / loop-closure residual of the solved positions (rad, and "
                 "lengths / the linkage's length scale)", r, RESIDUAL_FACTOR * tol.position, t=t)


def _recharted(problem) -> set:
    """The component pairs whose rates are solved in charts re-centred at each instant
    (:func:`kinacc.solve.chart.local_screws`: the S joints not holding an idle freedom): their
    rates are not derivatives of the stored angles, so they are checked as joints
    (:func:`joint_checks`), and their virtual links are left out of the link checks."""
    if not problem.linkage.joints:
        return set()
    from ..solve.chart import movable

    return {i for joint in movable(problem.linkage, problem.held) for i in joint.components}


def rate_checks(stencil: Result, picks, steps: Steps, noise: dict, weights, skip=()) -> list:
    """Pair rates against differences of positions; accelerations against differences of rates.

    Parameters
    ----------
    stencil : Result
        Solved at every stencil instant (sorted, as ``analyse`` reports them).
    picks : ndarray of int, shape (M, 5)
        Index into ``stencil`` of each centre's stencil instants.
    weights : ndarray, shape (n,)
        Column weights (prismatic variables in length scales).
    """
    linkage = stencil.linkage
    keep = [j for j in range(len(linkage.pairs)) if j not in skip]
    names = [linkage.pair_names[j] for j in keep]
    h = steps.h
    t = stencil.t[picks[:, 2]]
    weights = np.asarray(weights)[keep]
    q = stencil.q[:, keep][picks] / weights
    angular = np.array([linkage.pairs[j].is_angular for j in keep])
    # R angles are defined modulo 2π: difference them against the centre, wrapped (H angles
    # are not periodic: a turn also slides the pair)
    periodic = np.array([linkage.pairs[j].is_periodic for j in keep], dtype=bool)
    dq = q - q[:, 2:3]
    dq[..., periodic] = np.remainder(dq[..., periodic] + np.pi, 2 * np.pi) - np.pi
    qd = stencil.qd[:, keep][picks] / weights
    qdd = stencil.qdd[:, keep][picks] / weights
    S_v = float(np.max(np.abs(qd[:, 2]), initial=0.0))
    S_a = float(np.max(np.abs(qdd[:, 2]), initial=0.0))
    per = " (P pairs in length scales)" if not angular.all() else ""
    scale_v, tol_v = fd_bounds(steps, 1, noise["q"], S_v)
    scale_a, tol_a = fd_bounds(steps, 1, noise["v"], S_a)
    velocity, t_v, where_v = _largest(np.abs(first_derivative(dq, h) - qd[:, 2]), scale_v, t, names)
    acceleration, t_a, where_a = _largest(np.abs(first_derivative(qd, h) - qdd[:, 2]), scale_a,
                                          t, names)
    return [
        Check("velocity", "pair rates vs differences of the solved positions", velocity, tol_v,
              t=t_v, where=where_v, relative_to=_basis("|q̇|", S_v, scale_v, "rad/s" + per)),
        Check("acceleration", "pair accelerations vs differences of the solved rates",
              acceleration, tol_a, t=t_a, where=where_a,
              relative_to=_basis("|q̈|", S_a, scale_a, "rad/s²" + per)),
    ]


def rotation_checks(stencil: Result, picks, steps: Steps, noise: dict, skip=()) -> list:
    """Absolute angular velocities and Adams-style vectors from rotation matrices alone.

    ``Ω = vee(Ṙ Rᵀ)`` and ``α^abs = vee(skew(R̈ Rᵀ))`` (module docstring), with ``R`` from
    :func:`kinacc.solve.kinematics.link_poses` at the stencil instants; ``α#_ik = α_k^abs − α_i^abs``.
    The component pairs ``skip`` (re-charted S joints) and their virtual links are left out:
    :func:`joint_checks` checks those joints whole.
    """
    linkage = stencil.linkage
    h = steps.h
    centre = picks[:, 2]
    t = stencil.t[centre]
    poses = link_poses(linkage, stencil.q)
    hidden = {linkage.pairs[j].child for j in skip} - set(linkage.real_links)
    links = [link for link in linkage.links if link != linkage.fixed and link not in hidden]
    R = np.stack([poses[link][:, :3, :3][picks] for link in links], axis=2)  # (M, 5, L, 3, 3)
    Rt = np.swapaxes(R[:, 2], -1, -2)
    omega_fd = _vee(first_derivative(R, h) @ Rt)
    alpha_fd = _vee(second_derivative(R, h) @ Rt)
    omega = np.stack([stencil.twists[link][centre, :3] for link in links], axis=1)
    S_w = float(np.max(np.linalg.norm(omega, axis=-1), initial=0.0))
    scale_w, tol_w = fd_bounds(steps, 1, noise["R"], S_w)
    w_err, t_w, where_w = _largest(np.linalg.norm(omega_fd - omega, axis=-1), scale_w, t,
                                   [f"link {link}" for link in links])
    absolute = {link: alpha_fd[:, i] for i, link in enumerate(links)}
    absolute[linkage.fixed] = np.zeros((len(centre), 3))
    for link in hidden:
        absolute[link] = np.full((len(centre), 3), np.nan)
    angular = [j for j, p in enumerate(linkage.pairs) if p.is_angular and j not in skip]
    sharp_fd = np.stack([absolute[linkage.pairs[j].child] - absolute[linkage.pairs[j].parent]
                         for j in angular], axis=1) if angular else np.zeros((len(centre), 0, 3))
    sharp = stencil.adams[centre][:, angular]
    S_s = float(np.max(np.linalg.norm(sharp, axis=-1), initial=0.0))
    scale_s, tol_s = fd_bounds(steps, 2, 2 * noise["R"], S_s)  # two links' α^abs
    s_err, t_s, where_s = _largest(np.linalg.norm(sharp_fd - sharp, axis=-1), scale_s, t,
                                   [linkage.pairs[j].name for j in angular])
    return [
        Check("link_angular_velocity", "link angular velocities vs vee(Ṙ Rᵀ), R from forward kinematics",
              w_err, tol_w, t=t_w, where=where_w,
              relative_to=_basis("|Ω|", S_w, scale_w, "rad/s")),
        Check("adams_vector", "Adams-style α# vs α_child − α_parent, α = d/dt vee(Ṙ Rᵀ)",
              s_err, tol_s, t=t_s, where=where_s,
              relative_to=_basis("|α#|", S_s, scale_s, "rad/s²")),
    ]


def joint_checks(stencil: Result, picks, steps: Steps, noise: dict) -> list:
    """S and U joints whole (:mod:`kinacc.derive.joints`), from the solved link orientations.

    With ``R_rel = R_parentᵀ R_child`` (in the parent's frame) at the stencil instants:
    ``ω_rel = R_parent vee(Ṙ_rel R_relᵀ)``, ``α_rel = R_parent vee(skew(R̈_rel R_relᵀ))`` (the
    derivative in the parent) and ``α# = α_child^abs − α_parent^abs`` (in the ground), against
    the joint's vectors composed from its components
    (:func:`kinacc.geometry.adams.composed_relative`, ``α# = α_rel + Ω_parent × ω_rel``).
    """
    from ..geometry.adams import composed_relative

    linkage = stencil.linkage
    joints = [j for j in linkage.joints if j.is_vector]
    if not joints:
        return []
    h = steps.h
    centre = picks[:, 2]
    t = stencil.t[centre]
    poses = link_poses(linkage, stencil.q)
    names = [j.name for j in joints]
    omega_err, alpha_err, sharp_err, S = [], [], [], [0.0, 0.0, 0.0]
    for joint in joints:
        P = poses[joint.parent][:, :3, :3][picks]                    # (M, 5, 3, 3)
        C = poses[joint.child][:, :3, :3][picks]
        R = np.swapaxes(P, -1, -2) @ C
        Rt = np.swapaxes(R[:, 2], -1, -2)
        P0 = P[:, 2]
        omega_fd = np.einsum("mij,mj->mi", P0, _vee(first_derivative(R, h) @ Rt))
        alpha_fd = np.einsum("mij,mj->mi", P0, _vee(second_derivative(R, h) @ Rt))
        absolute_c = _vee(second_derivative(C, h) @ np.swapaxes(C[:, 2], -1, -2))
        absolute_p = _vee(second_derivative(P, h) @ np.swapaxes(P0, -1, -2))
        comps = list(joint.components)
        omega, alpha = composed_relative(stencil.screws[centre][:, comps, :3],
                                         stencil.qd[centre][:, comps], stencil.qdd[centre][:, comps])
        sharp = alpha + np.cross(stencil.twists[joint.parent][centre, :3], omega)
        for k, (value, fd) in enumerate(((omega, omega_fd), (alpha, alpha_fd),
                                         (sharp, absolute_c - absolute_p))):
            S[k] = max(S[k], float(np.max(np.linalg.norm(value, axis=-1), initial=0.0)))
            (omega_err, alpha_err, sharp_err)[k].append(np.linalg.norm(fd - value, axis=-1))
    scale_w, tol_w = fd_bounds(steps, 1, 2 * noise["R"], S[0])
    scale_a, tol_a = fd_bounds(steps, 2, 2 * noise["R"], S[1])
    scale_s, tol_s = fd_bounds(steps, 2, 2 * noise["R"], S[2])
    checks = []
    for name, title, errors, scale, tolerance, what, unit in (
            ("joint_angular_velocity", "S and U joints: ω_rel vs R_parent vee(Ṙ_rel R_relᵀ)",
             omega_err, scale_w, tol_w, "|ω_rel|", "rad/s"),
            ("joint_angular_acceleration", ("S and U joints: α_rel (d/dt in the parent) vs "
                                            "R_parent vee(skew(R̈_rel R_relᵀ))"), alpha_err, scale_a, tol_a, "|α_rel|", "rad/s²"),
            ("joint_adams_vector", ("S and U joints: α# = α_rel + Ω_parent × ω_rel vs "
                                    "α_child − α_parent"), sharp_err, scale_s, tol_s, "|α#|", "rad/s²")):
        error, at, where = _largest(np.stack(errors, axis=1), scale, t, names)
        largest = S[("|ω_rel|", "|α_rel|", "|α#|").index(what)]
        checks.append(Check(name, title, error, tolerance, t=at, where=where,
                            relative_to=_basis(what, largest, scale, unit)))
    return checks


def _vee(M):
    """Axial vector of the antisymmetric part of ``M`` (shape (..., 3, 3)) → shape (..., 3)."""
    return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0],
                           M[..., 1, 0] - M[..., 0, 1]], axis=-1)


def identity_checks(result: Result) -> list:
    """The identities of ``theory.md`` at every sample, relative to the magnitudes involved.

    ``E · s = 0``; ``α# · s = α``; ``E = 0`` for pairs on the fixed link. The scale is the
    largest of ``|α#|``, ``|α|`` and ``|Ω_parent| |ω|`` over the motion (the sizes of the terms
    of ``α# = α s + Ω_parent × ω s``), so that rounding is measured against them even where
    ``α#`` vanishes.
    """
    return _identity_checks(*_identity_errors(result))


def _identity_errors(result: Result):
    """``S = max |α#|``, ``terms = max(|α|, |Ω_parent| |ω|)`` and the largest error of each
    identity of :func:`identity_checks` with its instant and pair, not yet divided by the
    scale."""
    linkage = result.linkage
    angular = [j for j, p in enumerate(linkage.pairs) if p.is_angular]
    names = [linkage.pairs[j].name for j in angular]
    s = result.screws[:, angular, :3]
    sharp = result.adams[:, angular]
    E = result.difference[:, angular]
    S = float(np.max(np.linalg.norm(sharp, axis=-1), initial=0.0))
    parents = [linkage.pairs[j].parent for j in angular]
    terms = max([float(np.max(np.abs(result.qdd[:, angular]), initial=0.0))]
                + [float(np.max(np.linalg.norm(result.twists[p][:, :3], axis=-1)
                                * np.abs(result.qd[:, j]), initial=0.0))
                   for p, j in zip(parents, angular)])
    perpendicular = _largest(np.abs(np.sum(E * s, axis=-1)), 1.0, result.t, names)
    axial = _largest(np.abs(np.sum(sharp * s, axis=-1) - result.qdd[:, angular]), 1.0, result.t,
                     names)
    grounded = [i for i, j in enumerate(angular) if linkage.fixed in (linkage.pairs[j].parent,
                                                                      linkage.pairs[j].child)]
    fixed = _largest(np.linalg.norm(E[:, grounded], axis=-1), 1.0, result.t,
                     [names[i] for i in grounded])
    return S, terms, [perpendicular, axial, fixed]


def _identity_checks(S: float, terms: float, errors) -> list:
    basis = f"max |α#| = {S:.3g} rad/s²"
    if terms > S:
        basis += f" (below max(|α|, |Ω_parent| |ω|) = {terms:.3g}, used instead)"
        S = terms

    def relative(value):
        return value / S if S > 0 else (0.0 if value == 0 else math.inf)

    (perpendicular, t_p, w_p), (axial, t_a, w_a), (fixed, t_f, w_f) = errors
    return [
        Check("perpendicular", "E = α# − α s is perpendicular to the axis", relative(perpendicular),
              IDENTITY, t=t_p, where=w_p, relative_to=basis),
        Check("axial", "axial component of α# equals the relative α", relative(axial), IDENTITY,
              t=t_a, where=w_a, relative_to=basis),
        Check("fixed_link", "E = 0 for pairs on the fixed link", relative(fixed), IDENTITY,
              t=t_f, where=w_f, relative_to=basis),
    ]
