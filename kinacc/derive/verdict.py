"""Where and why the Adams-style joint acceleration departs from the relative one.

Pure functions over the arrays of a :class:`~kinacc.analysis.Result`, vectorised over samples.
The difference of the two is (``theory.md``, the Adams-style joint acceleration)

    E = α# − α s = Ω_parent × (ω s),        E ⟂ s,        |α#|² = α² + |E|²,

so ``α#·s = α`` always, and ``|α#| = |α|`` exactly when ``E = 0``, which happens for a reason
this module names, in this order of precedence:

* the pair is prismatic: it has no angular acceleration at all (``α# = 0``);
* the pair is adjacent to the fixed link (``Ω_parent = 0``, or ``Ω_child = 0`` and
  ``Ω_parent = −ω s``);
* all angular pair axes are parallel (a Schönflies motion, planar linkages included), hence
  ``Ω_parent ∥ s``;
* ``ω = 0`` at that instant;
* the parent or the child link does not rotate at that instant (``Ω = 0``; for the child,
  ``Ω_parent = −ω s``);
* ``Ω_parent ∥ s`` for another reason;

and otherwise the two *differ*.
"""

from __future__ import annotations

import numpy as np

from ..core.record import frozen
from ..solve.kinematics import link_poses

#: Reason codes, in order of precedence (module docstring).
PRISMATIC, FIXED, SCHOENFLIES, NO_RATE, PARENT_STILL, CHILD_STILL, PARALLEL, DIFFERS = range(8)
#: The codes under which |α#| = |α|.
AGREEING = (FIXED, SCHOENFLIES, NO_RATE, PARENT_STILL, CHILD_STILL, PARALLEL)

_TEXT = {
    PRISMATIC: "no angular acceleration (prismatic)",
    FIXED: "agrees: adjacent to the fixed link",
    SCHOENFLIES: "agrees: Schönflies (parallel axes)",
    NO_RATE: "agrees: ω = 0",
    PARENT_STILL: "agrees: link {parent} does not rotate",
    CHILD_STILL: "agrees: link {child} does not rotate",
    PARALLEL: "agrees: Ω_parent ∥ axis",
    DIFFERS: "differs",
}

#: The reason codes' names in JSON and CSV (``compare``), indexed by code.
CODE_NAMES = ("prismatic", "fixed_link", "schoenflies", "no_rate", "parent_still",
              "child_still", "parallel", "differs")
#: The name of the summary's code -1 (agrees everywhere, for different reasons).
AGREES_NAME = "agrees"

#: A rate is zero when below this fraction of the largest angular rate at that instant (pair
#: rates or link angular velocities). Rates are solved from linear systems of condition
#: ≤ 1e8 (:class:`kinacc.solve.tolerances.Tolerances`), typically ≤ 1e3, so a rate that is zero in
#: exact arithmetic comes out below ~1e-13 of the largest; 1e-9 leaves four orders of margin
#: while no physical rate of interest is a billion times smaller than the others.
RATE_ZERO = 1e-9
#: Two unit vectors are parallel when ``|a × b|`` (the sine of their angle) is below this. Axes
#: come from products of a few rotations, exact to ~1e-15; same margin as :data:`RATE_ZERO`.
PARALLEL_SINE = 1e-9
#: ``|α#| − |α|`` counts only above this fraction of the instant's acceleration scale (the
#: largest |α|, |α#| or squared angular rate): below it is rounding of the arithmetic
#: (~1e-16 relative) carried through a few products, with four orders of margin.
NOISE = 1e-12
#: The summary counts the samples where |α#| and |α| differ by more than this fraction of |α|.
DIFFERENCE_SHARE = 0.01


@frozen
class Comparison:
    """Relative and Adams-style joint accelerations side by side; N samples, n pairs.

    Attributes
    ----------
    t : ndarray, shape (N,)
    relative : ndarray, shape (N, n)
        Relative joint acceleration ``α`` (signed; 0 for prismatic pairs, whose linear
        acceleration is not compared).
    adams : ndarray, shape (N, n)
        ``|α#|``, what Adams prints by default.
    axial : ndarray, shape (N, n)
        ``α#·s``, the axial component of ``α#``, equal to ``α``.
    perpendicular : ndarray, shape (N, n)
        ``|E|``, the part of ``α#`` perpendicular to the axis.
    excess : ndarray, shape (N, n)
        ``|α#| − |α|`` (≥ 0 up to rounding).
    relative_difference : ndarray, shape (N, n)
        ``(|α#| − |α|) / |α|``; ``inf`` where ``α = 0`` but ``α# ≠ 0``; 0 where the excess is
        rounding (:data:`NOISE`).
    reason : ndarray of int, shape (N, n)
        One of the codes of this module (module docstring).
    significant : ndarray of bool, shape (N, n)
        Whether the excess is above rounding.
    """

    t: np.ndarray
    relative: np.ndarray
    adams: np.ndarray
    axial: np.ndarray
    perpendicular: np.ndarray
    excess: np.ndarray
    relative_difference: np.ndarray
    reason: np.ndarray
    significant: np.ndarray

    @property
    def agrees(self) -> np.ndarray:
        """Boolean (N, n): ``E = 0`` for one of the named reasons."""
        return np.isin(self.reason, AGREEING)

    @property
    def differs_by_share(self) -> np.ndarray:
        """Boolean (N, n): |α#| and |α| differ by more than :data:`DIFFERENCE_SHARE` of |α|."""
        return self.significant & (self.excess > DIFFERENCE_SHARE * np.abs(self.relative))


def angular_rate_scale(result) -> np.ndarray:
    """The largest angular rate at each instant: of the pairs and of the links, shape (N,).

    ``W = max(max_j |ω_j| over angular pairs, max_links |Ω_link|)``.
    """
    angular = np.array([p.is_angular for p in result.linkage.pairs])
    rates = np.abs(result.qd[:, angular]) if angular.any() else np.zeros((len(result.t), 0))
    links = np.stack([np.linalg.norm(V[:, :3], axis=-1) for V in result.twists.values()], axis=1)
    return np.max(np.concatenate([rates, links], axis=1), axis=1, initial=0.0)


def reasons(result) -> np.ndarray:
    """Why ``α#`` and ``α s`` agree or differ, for every sample and pair.

    Parameters
    ----------
    result : Result
        N samples, n pairs.

    Returns
    -------
    reason : ndarray of int, shape (N, n)
        The first reason that applies, in the order of the module docstring.
    """
    linkage = result.linkage
    pairs = linkage.pairs
    N, n = result.qd.shape
    angular = np.array([p.is_angular for p in pairs])
    adjacent = np.array([linkage.fixed in (p.parent, p.child) for p in pairs])
    s = result.axes
    W = angular_rate_scale(result)[:, None]                                       # (N, 1)
    omega_parent = np.stack([result.twists[p.parent][:, :3] for p in pairs], axis=1)
    omega_child = np.stack([result.twists[p.child][:, :3] for p in pairs], axis=1)

    if angular.any():
        reference = s[:, np.flatnonzero(angular)[0]]                             # (N, 3)
        sines = np.linalg.norm(np.cross(s[:, angular], reference[:, None]), axis=-1)
        schoenflies = np.all(sines <= PARALLEL_SINE, axis=1)[:, None]           # (N, 1)
    else:
        schoenflies = np.zeros((N, 1), dtype=bool)
    no_rate = np.abs(result.qd) <= RATE_ZERO * W
    parent_still = np.linalg.norm(omega_parent, axis=-1) <= RATE_ZERO * W
    child_still = np.linalg.norm(omega_child, axis=-1) <= RATE_ZERO * W
    parent_norm = np.linalg.norm(omega_parent, axis=-1)
    parallel = np.linalg.norm(np.cross(omega_parent, s), axis=-1) <= PARALLEL_SINE * parent_norm

    conditions = [
        np.broadcast_to(~angular, (N, n)),
        np.broadcast_to(adjacent, (N, n)),
        np.broadcast_to(schoenflies, (N, n)),
        no_rate, parent_still, child_still, parallel,
    ]
    codes = [PRISMATIC, FIXED, SCHOENFLIES, NO_RATE, PARENT_STILL, CHILD_STILL, PARALLEL]
    return np.select(conditions, codes, default=DIFFERS)


def compare(result) -> Comparison:
    """The side-by-side comparison of every sample and pair (:class:`Comparison`)."""
    angular = np.array([p.is_angular for p in result.linkage.pairs])
    relative = np.where(angular, result.qdd, 0.0)
    adams = result.adams_magnitude
    axial = np.einsum("nji,nji->nj", result.adams, result.axes) * angular
    perpendicular = np.linalg.norm(result.difference, axis=-1) * angular
    excess = adams - np.abs(relative)
    scale = np.maximum(np.max(np.maximum(adams, np.abs(relative)), axis=1, initial=0.0),
                       angular_rate_scale(result) ** 2)[:, None]
    significant = np.abs(excess) > NOISE * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.abs(relative) > 0, excess / np.abs(relative), np.inf)
    relative_difference = np.where(significant, ratio, 0.0)
    return Comparison(result.t, relative, adams, axial, perpendicular, excess,
                      relative_difference, reasons(result), significant)


@frozen
class Summary:
    """The comparison over a whole motion, per pair (n pairs).

    Attributes
    ----------
    largest : ndarray, shape (n,)
        ``max_t |(|α#| − |α|)|`` (0 where it is rounding everywhere).
    at : ndarray, shape (n,)
        The instant of the largest (NaN where ``largest`` is 0); the first such instant.
    share : ndarray, shape (n,)
        Fraction of the samples where the two differ by more than :data:`DIFFERENCE_SHARE`.
    reason : ndarray of int, shape (n,)
        The reason code shared by every sample, or :data:`DIFFERS` if the pair differs at some
        sample, or -1 if it agrees everywhere for different reasons.
    samples : int
    start, stop : float
        The first and last instant (NaN without samples).
    """

    largest: np.ndarray
    at: np.ndarray
    share: np.ndarray
    reason: np.ndarray
    samples: int
    start: float = float("nan")
    stop: float = float("nan")


def _gap(comparison: Comparison) -> np.ndarray:
    """``|(|α#| − |α|)|`` where it is above rounding, else 0; shape (N, n)."""
    return np.where(comparison.significant, np.abs(comparison.excess), 0.0)


def summarise(comparison: Comparison) -> Summary:
    """Summary of a comparison over all its samples (:class:`Summary`)."""
    running = RunningSummary()
    running.add(comparison)
    return running.summary()


class RunningSummary:
    """:class:`Summary` of consecutive pieces of one motion, added one after the other
    (:func:`kinacc.analysis.analyse_chunks`), in memory of one piece: running maxima with
    their first instants, counts, and the reason codes seen. :meth:`summary` is the summary of
    the pieces joined, number for number (``tests/test_verdict.py``).
    """

    def __init__(self):
        self.samples = 0
        self.start = self.stop = float("nan")
        self.largest = self.at = self.count = self.first = self.same = self.differs = None

    def add(self, comparison: Comparison) -> None:
        N = len(comparison.t)
        if N == 0:
            return
        size = _gap(comparison)
        worst = np.argmax(size, axis=0)                      # first largest in this piece
        largest = size[worst, np.arange(size.shape[1])]
        code = comparison.reason
        same = np.all(code == code[:1], axis=0)
        differs = np.any(code == DIFFERS, axis=0)
        count = np.count_nonzero(comparison.differs_by_share, axis=0)
        if self.largest is None:
            self.largest, self.at = largest, comparison.t[worst]
            self.first, self.same, self.differs, self.count = code[0], same, differs, count
            self.start = float(comparison.t[0])
        else:
            later = largest > self.largest                   # ties keep the earlier instant
            self.largest = np.where(later, largest, self.largest)
            self.at = np.where(later, comparison.t[worst], self.at)
            self.same = self.same & same & (code[0] == self.first)
            self.differs = self.differs | differs
            self.count = self.count + count
        self.stop = float(comparison.t[-1])
        self.samples += N

    def summary(self) -> Summary:
        if self.largest is None:
            raise ValueError("no samples to summarise")
        at = np.where(self.largest > 0, self.at, np.nan)
        share = self.count / self.samples
        reason = np.where(self.same, self.first, np.where(self.differs, DIFFERS, -1))
        return Summary(self.largest, at, share, reason, self.samples, self.start, self.stop)


def code_name(code: int) -> str:
    """The name of a reason code in JSON and CSV (:data:`CODE_NAMES`; -1 is ``"agrees"``)."""
    return AGREES_NAME if code == -1 else CODE_NAMES[int(code)]


def reason_text(code: int, pair) -> str:
    """What a reason code means for ``pair``, e.g. ``"agrees: link 6 does not rotate"``."""
    if code == -1:
        return "agrees at every sample"
    return _TEXT[int(code)].format(parent=pair.parent, child=pair.child)


def axis_frame_components(result) -> np.ndarray:
    """``α#`` in a frame aligned with each pair's axis, fixed in the parent link.

    The frame is the parent-side pair frame ``ground2parent · before``: its z axis is the pair
    axis ``s``, its x axis (proximal DH) the common normal from the previous axis. So
    component z is ``α#·s = α`` and components x, y are those of ``E`` (``E ⟂ s``).

    Returns
    -------
    components : ndarray, shape (N, n, 3)
        ``(α#·x, α#·y, α#·s)``; zero for prismatic pairs.
    """
    poses = link_poses(result.linkage, result.q)
    out = np.empty(result.adams.shape)
    for j, pair in enumerate(result.linkage.pairs):
        R = (poses[pair.parent] @ pair.before)[:, :3, :3]                     # (N, 3, 3)
        out[:, j] = np.einsum("nik,ni->nk", R, result.adams[:, j])             # Rᵀ α#
    return out
