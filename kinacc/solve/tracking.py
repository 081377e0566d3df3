"""Following one branch of a wrist-partitioned arm along the motion, from closed-form solutions.

All inverse solutions at every instant come from :func:`kinacc.solve.wrist.candidates` in one
vectorised call; the branch is then followed by matching each instant's solutions to the
previous instant's (nearest, largest pair difference modulo 2π; ``theory.md``: a branch is
chosen once and then followed continuously). The closed form's slots keep their identity away
from singular configurations, so the nearest slot to the current one is found for all later
instants at once and the path moves on to the first change (after many changes, the maps of
all slots are composed by a prefix scan). The followed path is checked, in time order:

* **exists** — some solution is left at the instant (else the pose is out of reach);
* **no jump** — the match is within ``Tolerances.max_step`` of the path extrapolated from the two
  previous instants; else the interval is subdivided (closed form again, up to
  ``Tolerances.max_bisections`` halvings) and, if the jump remains, the branch ceases to exist
  there (it met another and vanished: a workspace boundary);
* **no crossing** — the signed singularity functions of :func:`kinacc.solve.wrist.singularity_functions`
  (shoulder, elbow, wrist; zero exactly where two branches meet) keep their signs; a change
  means the motion passes through a singular configuration and leaves the branch for another;
* **no meeting** — no other solution at the instant is within ``Tolerances.branch_meet``.

Away from other branches the matching provably keeps the slot and finds nothing, so
:func:`_one_slot` first computes the followed slot alone (and its wrist partner) with lower
bounds for the distance to the others; only where it cannot prove that does the matching over
all candidates run — with the same result where both apply, to the last bit.

The followed solutions are then checked against their poses by forward kinematics (to
:data:`kinacc.solve.wrist.POSE_TOLERANCE`, Newton-polished where needed) and unwrapped into
continuous angles.

A crossing or meeting stops the analysis (:class:`~kinacc.core.errors.AnalysisError`, naming the
instant and the condition) unless switches are allowed; then it is reported as a
:class:`BranchSwitch` and the path continues — never silently.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.errors import AnalysisError
from ..core.record import frozen
from ..model.motion import Branch, Motion
from . import wrist
from .position import prescribe
from .tolerances import DEFAULT, Tolerances

TWO_PI = 2 * math.pi
DEAD = wrist.MAX_SOLUTIONS  # the absorbing "no solution" slot of the transition maps
#: Slot changes followed one at a time before the prefix scan of all slots takes over.
LINEAR_CHANGES = 16
#: The start solution must be this near (rad) to one of the closed form's candidates.
START_MATCH = 1e-6
#: Rounding allowance (rad) in :func:`_one_slot`'s proof that the nearest-slot match keeps the
#: slot: its distances are computed with errors ~1e-15, far below this.
SLOT_MARGIN = 1e-9

#: What each singularity function's zero means, for messages.
CONDITIONS = {
    "shoulder": "a shoulder singularity (the wrist centre crosses the plane through axis 1 "
                "parallel to axis 2)",
    "elbow": "an elbow singularity (the arm is stretched or folded: axes 2, 3 and the wrist "
             "centre coplanar)",
    "wrist": "a wrist singularity (axes 4, 5 and 6 coplanar: theta5 = 0 or pi)",
    "arm": "a singularity of pairs 1-3 (they cannot move the wrist centre in some direction)",
    "meet": "a singular configuration where two solutions meet",
}


@frozen
class BranchSwitch:
    """The followed path left one branch for another (only with switches allowed).

    Attributes
    ----------
    t : float
        Estimated instant (s): where the singularity function crosses zero, interpolated
        linearly between the two instants around it.
    between : tuple of float
        The instants of the motion's samples around the switch.
    condition : str
        ``"shoulder"``, ``"elbow"``, ``"wrist"``, ``"arm"`` or ``"meet"``.
    before, after : str
        The branch's name (or ``"solution i"``, its index in ``kinacc branches`` there) on
        either side.
    """

    t: float
    between: tuple
    condition: str
    before: str
    after: str

    def message(self) -> str:
        return (f"the motion passes through {CONDITIONS[self.condition]}; it continues on "
                f"branch '{self.after}' (was '{self.before}')")

    def as_dict(self) -> dict:
        return {"t": self.t, "between": list(self.between), "condition": self.condition,
                "from": self.before, "to": self.after}


def _wrapped_distance(a, b, in_range=True):
    """Largest difference ``max_j |a_j − b_j|`` with angles modulo 2π (all pairs revolute).

    ``in_range``: both are in (−π, π], so that ``|Δ|`` modulo 2π is ``min(|Δ|, 2π − |Δ|)``
    (the fast path, a few passes over the arrays); NaN stays NaN.
    """
    d = np.abs(np.asarray(a, dtype=float) - b)
    if not in_range:   # d mod 2π, d ≥ 0 (np.remainder's general rule costs ~4× this)
        d -= TWO_PI * np.floor(d * (1.0 / TWO_PI))
    np.minimum(d, 2 * math.pi - d, out=d)
    largest = d[..., 0].copy()
    for j in range(1, d.shape[-1]):
        np.maximum(largest, d[..., j], out=largest)
    return largest


def follow_wrist(problem, motion: Motion, times, at, branch: Branch, tol: Tolerances = DEFAULT,
                 allow_switch: bool = False, chunk: int | None = None):
    """Positions along ``times`` (and at the instants ``at``) on the chosen branch, by the
    closed form, or None if ``problem`` is not a wrist-partitioned arm's.

    With ``chunk``, the poses are evaluated and matched that many instants at a time, each
    piece starting from the last solution of the one before, so that the memory of the closed
    form's candidates (8 solutions per instant) stays bounded on long grids.

    Parameters
    ----------
    times : ndarray, shape (N,)
        The grid instants to follow the branch along (increasing).
    at : ndarray, shape (K,) or None
        Instants to report instead of the grid (sorted); they are followed in time order with
        the grid.
    chunk : int, optional
        Instants per piece; default all at once.

    Returns
    -------
    report_t : ndarray, shape (M,)
    report_q : ndarray, shape (M, 6)
        Continuous (unwrapped) pair variables at the reported instants.
    switches : tuple of BranchSwitch

    Raises
    ------
    AnalysisError
        No solution at the start or along the way, a crossing or meeting of branches (unless
        ``allow_switch``), or a branch that ceases to exist, naming the instant and the reason.
    """
    arm = wrist.detect(problem)
    if arm is None:
        return None
    times = np.asarray(times, dtype=float)
    if at is None:
        followed, report = times, np.arange(len(times))
    else:
        followed, report = _merge(times, np.asarray(at, dtype=float))
    chunk = chunk or len(followed)
    Q = np.empty((len(followed), len(problem.linkage.pairs)))
    switches = []
    q0 = None
    for first in range(0, max(len(followed) - 1, 1), chunk):
        piece = followed[first:first + chunk + 1]
        prescribed = prescribe(problem, motion, piece)
        if q0 is None:
            q0 = start(problem, prescribed, branch)
        part, found = follow(arm, motion, prescribed.t, prescribed.pose, q0, tol, allow_switch)
        Q[first:first + len(piece)] = part
        switches.extend(found)
        q0 = part[-1]
    return followed[report], Q[report], tuple(switches)


def _merge(grid, at):
    """Sorted union of the grid and the report instants (equal ones once), and where the
    report instants are in it."""
    both = np.concatenate([grid, at])
    order = np.argsort(both, kind="stable")
    merged = both[order]
    keep = np.ones(len(merged), dtype=bool)
    keep[1:] = np.diff(merged) > 1e-14 * np.maximum(1.0, np.abs(merged[1:]))
    position = np.cumsum(keep) - 1                      # index in the kept list of each entry
    index_of = np.empty(len(both), dtype=int)
    index_of[order] = position
    return merged[keep], index_of[len(grid):]


def start(problem, prescribed, branch: Branch):
    """The verified solution at the first instant that ``branch`` selects, shape (6,)."""
    from .branch import enumerate_solutions, select

    first = prescribed.row(0)
    solutions = enumerate_solutions(problem, first)
    try:
        q0 = select(problem, solutions, branch).q.copy()
    except AnalysisError as error:
        raise AnalysisError(error.args[0], t=float(first.t[0])) from None
    for index, value in branch.near.items():     # keep the 2π turn the file's 'near' gives
        q0[index] += 2 * math.pi * round((value - q0[index]) / (2 * math.pi))
    return q0


def follow(arm, motion, t, pose, q0, tol: Tolerances = DEFAULT, allow_switch: bool = False):
    """Follow the solution ``q0`` at ``t[0]`` through the poses ``pose`` (module docstring).

    Parameters
    ----------
    t : ndarray, shape (N,)
    pose : ndarray, shape (N, 4, 4)
    q0 : ndarray, shape (6,)
        A solution at ``t[0]``.

    Returns
    -------
    Q : ndarray, shape (N, 6)
        Unwrapped, continuous from ``q0``.
    switches : list of BranchSwitch
    """
    shortcut = _one_slot(arm, t, pose, q0, tol)
    if shortcut is not None:
        return _finish(arm, t, shortcut[0], pose, q0, shortcut[1]), []
    cand, degenerate = wrist.candidates(arm, pose)
    if np.any(degenerate):
        k = int(np.argmax(degenerate))
        raise AnalysisError("singular pose: infinitely many inverse solutions (the wrist centre "
                            "is on axis 1, or on axis 2 or 3)", t=float(t[k]))
    s0, gap = _start_slot(cand[0], q0)
    if not gap < START_MATCH:
        raise AnalysisError("the start solution is not among the closed-form solutions "
                            f"(nearest {gap:.3g} rad away)", t=float(t[0]))
    N = len(t)
    slots = _slots(cand, s0)
    switches = []
    scan_from = 1
    names_cache = {}
    refined = set()          # instants reached through a finer grid: their jump is checked
    while True:
        event = _first_event(arm, t, cand, slots, scan_from, tol, refined)
        if event is None:
            break
        kind, k, detail = event
        if kind == "dead":
            raise AnalysisError("no inverse solution: the pose is out of reach (outside the "
                                "workspace)", t=float(t[k]))
        if kind == "jump":
            slot = _refine(arm, motion, t, cand, slots, k, tol)
            if slot is None:
                condition = _condition(arm, cand[k - 1, slots[k - 1]])
                if not condition <= tol.condition:   # no grid can help: say what it is
                    raise AnalysisError(
                        f"singular configuration: cond(J) = {condition:.3g} (limit "
                        f"{tol.condition:g}); the branch cannot be followed from here (more "
                        "--intervals cannot help: start the motion elsewhere, or choose another "
                        "branch with --branch, see 'kinacc branches')", t=float(t[k - 1]))
                raise AnalysisError(
                    f"the branch ceases to exist between t = {t[k - 1]:.6g} and {t[k]:.6g} s: "
                    f"the followed solution meets another and vanishes (workspace boundary), "
                    f"or the motion is too fast for the grid (the nearest solution jumps by "
                    f"{detail:.3g} rad; limit {tol.max_step:g}); try more --intervals",
                    t=float(t[k]))
            slots[k] = slot
            slots[k:] = _slots(cand[k:], slot)
            refined.add(k)
            scan_from = k
            continue
        # a crossing (sign change between k-1 and k) or a meeting at k (named after it: the
        # names are undecided where branches meet)
        later = min(k + 1, N - 1) if kind == "meet" else k
        before = _label(arm, t, pose, cand[k - 1, slots[k - 1]], k - 1, names_cache)
        after = _label(arm, t, pose, cand[later, slots[later]], later, names_cache)
        if kind == "meet":
            when, condition = float(t[k]), "meet"
        else:
            condition, fraction = detail
            when = float(t[k - 1] + fraction * (t[k] - t[k - 1]))
        switch = BranchSwitch(when, (float(t[k - 1]), float(t[later])), condition, before, after)
        if not allow_switch:
            what = (f"two solutions meet here (within {tol.branch_meet:g} rad: a singular "
                    "configuration)" if condition == "meet" else
                    f"the motion passes through {CONDITIONS[condition]} between samples "
                    f"t = {t[k - 1]:.6g} and {t[k]:.6g} s")
            raise AnalysisError(f"{what}: branch '{before}' ends there and the motion would "
                                f"continue on '{after}'; use --allow-branch-switch to "
                                "continue, or change the motion or the branch", t=when)
        switches.append(switch)
        scan_from = k + 1
    return _finish(arm, t, cand[np.arange(N), slots], pose, q0), switches


def _finish(arm, t, Q, pose, q0, chain=None):
    """The followed solutions verified (:func:`_verify`) and unwrapped, continuous from ``q0``."""
    Q = np.unwrap(_verify(arm, t, Q, pose, chain), axis=0)
    Q += 2 * math.pi * np.round((q0 - Q[0]) / (2 * math.pi))
    return Q


def _start_slot(first, q0):
    """The slot of the candidates ``first`` (8, 6) nearest to the start solution ``q0``, and
    its distance (rad; inf if there is no candidate)."""
    gaps = _wrapped_distance(first, q0, in_range=False)
    gaps = np.where(np.isfinite(gaps), gaps, np.inf)
    s0 = int(np.argmin(gaps))
    return s0, float(gaps[s0])


def _nearest(cand, q, valid):
    """Slot of ``cand`` (M, 8, 6) nearest to ``q`` (M, 6) in each row, DEAD if none."""
    d = np.where(valid, _wrapped_distance(cand, q[:, None, :]), np.inf)
    return np.where(valid.any(axis=-1), np.argmin(d, axis=-1), DEAD)


def _slots(cand, s0):
    """Slots along the path from slot ``s0`` at the first instant, shape (N,).

    ``s_k`` is the slot at instant k nearest to ``s_{k−1}``. The path usually keeps its slot
    (the closed form's sign choices are continuous away from singular configurations), so the
    nearest slot to the current one is computed for every later instant at once and the path
    jumps to the first change; after :data:`LINEAR_CHANGES` changes (the quartic route's
    slots come in eigenvalue order) the maps of all slots are composed by a prefix scan.
    """
    N = len(cand)
    valid = np.all(np.isfinite(cand), axis=-1)
    slots = np.empty(N, dtype=np.intp)
    slots[0] = s0
    k, s = 0, int(s0)
    for _ in range(LINEAR_CHANGES):
        if k >= N - 1 or s == DEAD:
            slots[k:] = s
            return slots
        following = _nearest(cand[k + 1:], cand[k:-1, s], valid[k + 1:])
        moved = np.flatnonzero(following != s)
        if not moved.size:
            slots[k + 1:] = s
            return slots
        j = int(moved[0])
        slots[k + 1:k + 1 + j] = s
        k, s = k + 1 + j, int(following[j])
        slots[k] = s
    slots[k:] = _path(_transitions(cand[k:]), s)
    return slots


def _transitions(cand):
    """``F[k, i]``: the slot at instant k + 1 nearest to slot i at instant k, shape (N−1, 9);
    slot 8 is "no solution" and maps to itself, as do slots without a solution."""
    valid = np.all(np.isfinite(cand), axis=-1)
    F = np.full((cand.shape[0] - 1, wrist.MAX_SOLUTIONS + 1), DEAD, dtype=np.intp)
    for i in range(wrist.MAX_SOLUTIONS):
        F[:, i] = np.where(valid[:-1, i], _nearest(cand[1:], cand[:-1, i], valid[1:]), DEAD)
    return F


def _path(F, s0):
    """Slots along the path from ``s0``: ``s_k = F[k−1] ∘ … ∘ F[0] (s0)``, by a prefix scan
    (log₂ N compositions of all maps at once). Returns shape (len(F) + 1,)."""
    P = F.copy()
    offset = 1
    while offset < len(P):
        P[offset:] = np.take_along_axis(P[offset:], P[:-offset], axis=1)
        offset *= 2
    return np.concatenate([[s0], P[:, s0]])


def _first_event(arm, t, cand, slots, scan_from, tol, refined=frozenset()):
    """The first problem along the path at or after instant ``scan_from`` (module docstring):
    ``("dead", k, None)``, ``("jump", k, size)``, ``("cross", k, (condition, fraction))`` or
    ``("meet", k, distance)``; None if the path is clean."""
    N = len(t)
    if scan_from >= N:
        return None
    ks = np.arange(scan_from, N)
    dead = slots[ks] == DEAD
    first_dead = ks[np.argmax(dead)] if np.any(dead) else N
    stop = first_dead
    events = []
    if first_dead < N:
        events.append((first_dead, 0, ("dead", int(first_dead), None)))
    ks = np.arange(scan_from, stop)
    if ks.size:
        lo = max(scan_from - 2, 0)
        Q = cand[np.arange(lo, stop), slots[lo:stop]]                   # rows lo … stop−1
        row = ks - lo
        events += _path_events(arm, t, Q, ks, row, tol, refined)
        # meeting: another solution at the same instant within branch_meet
        d = _wrapped_distance(cand[ks], Q[row][:, None, :])
        d[np.arange(len(ks)), slots[ks]] = np.inf
        d = np.where(np.isfinite(d), d, np.inf).min(axis=-1)
        near = np.flatnonzero(d < tol.branch_meet)
        if near.size:
            events.append((int(ks[near[0]]), 1, ("meet", int(ks[near[0]]), float(d[near[0]]))))
    if not events:
        return None
    return min(events, key=lambda e: (e[0], e[1]))[2]


def _path_events(arm, t, Q, ks, row, tol, refined=frozenset(), chain=None):
    """The jump and crossing events of the path ``Q`` (rows: instants ``ks − row`` onwards)
    at instants ``ks`` (``Q[row]`` is the path there), as ``(k, priority, event)`` tuples;
    ``chain``: the forward kinematics of ``Q`` if already computed."""
    events = []
    # jump from the extrapolated path
    prev = Q[row - 1]
    pred = prev.copy()
    two = row >= 2
    if np.any(two):
        k2 = ks[two]
        ratio = ((t[k2] - t[k2 - 1]) / (t[k2 - 1] - t[k2 - 2]))[:, None]
        step = Q[row[two] - 1] - Q[row[two] - 2]
        step -= 2 * math.pi * np.rint(step / (2 * math.pi))
        pred[two] = prev[two] + ratio * step
    jump = _wrapped_distance(Q[row], pred, in_range=False)
    bad = np.flatnonzero((jump > tol.max_step) & ~np.isin(ks, list(refined)))
    if bad.size:
        events.append((int(ks[bad[0]]), 2, ("jump", int(ks[bad[0]]), float(jump[bad[0]]))))
    # crossing of a singular surface: a singularity function changes sign
    values, labels = wrist.singularity_functions(arm, Q, chain)
    change = np.sign(values[row]) * np.sign(values[row - 1]) < 0
    crossed = np.flatnonzero(np.any(change, axis=-1))
    if crossed.size:
        c = crossed[0]
        which = int(np.argmax(change[c]))
        a, b = values[row[c] - 1, which], values[row[c], which]
        events.append((int(ks[c]), 3, ("cross", int(ks[c]), (labels[which], a / (a - b)))))
    return events


def _one_slot(arm, t, pose, q0, tol):
    """:func:`follow`'s path, from the closed form of the followed slot alone — or None where
    this cannot prove that it is the path :func:`follow` takes on all candidates.

    The slot ``2 k + w`` of ``q0`` is followed (position root k, wrist root w). Its wrist
    partner ``2 k + 1 − w`` is computed too (the same position root, both wrist roots), so its
    distance is exact; the six solutions of the other position roots are at least as far as
    their ``(q1, q2, q3)`` alone (the distance is a maximum over pairs). With ``B_k`` the
    smallest of these lower bounds at instant k and ``δ_k`` the path's step from k − 1:

    * ``B_k ≥ branch_meet``: no other solution meets the path (no "meet" event);
    * ``B_k > 2 δ_k``: every other solution at k is farther from the path at k − 1 than the
      path at k (triangle inequality), so the nearest-slot match keeps the slot;

    and the path's jump and crossing checks are :func:`_path_events`'. When all hold at every
    instant, :func:`follow` on all eight candidates would find no event and keep the slot: the
    same path, to the last bit (the same arithmetic on the same numbers), at a quarter of the
    closed form's cost. Otherwise None, and :func:`follow` decides (and explains).

    Returns
    -------
    (Q, chain) or None
        The path (N, 6), and its forward kinematics (``wrist._chain``) for the pose check.
    """
    q123, degenerate = wrist.position_solutions(arm, wrist.wrist_centre(arm, pose))
    if np.any(degenerate) or len(t) < 2:
        return None
    R = pose[:, :3, :3]
    first = wrist.assemble(arm, q123[:1], wrist.orientation_solutions(arm, q123[:1], R[:1]))[0]
    s0, gap = _start_slot(first, q0)
    if not gap < START_MATCH:
        return None
    k0, w0 = divmod(s0, 2)
    own = q123[:, k0:k0 + 1]
    both = wrist.assemble(arm, own, wrist.orientation_solutions(arm, own, R))    # (N, 2, 6)
    Q, partner = both[:, w0], both[:, 1 - w0]
    if not np.all(np.isfinite(Q)):
        return None
    # the nearest other solution: lower bounds (NaN, no solution, counts as infinitely far)
    others = _wrapped_distance(q123, own, in_range=False)                         # (N, 4)
    others[:, k0] = np.inf
    others = np.where(np.isnan(others), np.inf, others).min(axis=-1)
    partner = _wrapped_distance(partner, Q)
    bound = np.minimum(others, np.where(np.isnan(partner), np.inf, partner))[1:]
    step = _wrapped_distance(Q[1:], Q[:-1])
    if not (np.all(bound >= tol.branch_meet) and np.all(bound > 2 * step + SLOT_MARGIN)):
        return None
    ks = np.arange(1, len(t))
    chain = wrist._chain(arm, Q, frames=True)
    if _path_events(arm, t, Q, ks, ks, tol, chain=chain):
        return None
    return Q, chain


def _refine(arm, motion, t, cand, slots, k, tol):
    """Follow the interval ``(t[k−1], t[k])`` on finer grids; the slot reached at ``t[k]``, or
    None if the jump remains after ``tol.max_bisections`` halvings."""
    q_prev = cand[k - 1, slots[k - 1]]
    q_prev2 = cand[k - 2, slots[k - 2]] if k >= 2 else None
    for depth in range(1, tol.max_bisections + 1):
        sub_t = np.linspace(t[k - 1], t[k], 2**depth + 1)
        sub_t[0], sub_t[-1] = t[k - 1], t[k]
        pose = motion.pose.evaluate(sub_t)[0]
        sub, degenerate = wrist.candidates(arm, pose)
        if np.any(degenerate):
            return None
        sub[0] = cand[k - 1]
        sub[-1] = cand[k]
        s = _slots(sub, slots[k - 1])
        if np.any(s == DEAD):
            return None
        Q = sub[np.arange(len(sub_t)), s]
        history = Q if q_prev2 is None else np.concatenate([q_prev2[None], Q])
        times = sub_t if q_prev2 is None else np.concatenate([[t[k - 2]], sub_t])
        step = np.diff(history, axis=0)
        step -= 2 * math.pi * np.rint(step / (2 * math.pi))
        dt = np.diff(times)
        pred = history[1:-1] + step[:-1] * (dt[1:] / dt[:-1])[:, None]
        jump = _wrapped_distance(history[2:], pred, in_range=False)
        first = _wrapped_distance(Q[1], q_prev) if q_prev2 is None else 0.0
        if np.all(jump <= tol.max_step) and first <= tol.max_step:
            return int(s[-1])
    return None


def _condition(arm, q) -> float:
    """cond(J) of the weighted rate equations at configuration ``q`` (shape (6,))."""
    from .kinematics import pair_axes, pair_screws

    linkage = arm.problem.linkage
    return float(arm.problem.conditions(pair_screws(linkage, pair_axes(linkage, q[None])))[0])


def _verify(arm, t, Q, pose, chain=None):
    """Check (and polish) the followed solutions; each must reproduce its pose."""
    position, rotation = wrist.pose_errors(arm, Q, pose, chain)
    bad = np.flatnonzero(~((position <= arm.position_tolerance) & (rotation <= wrist.POSE_TOLERANCE)))
    if bad.size:
        fixed, ok = _polish_rows(arm, Q[bad], pose[bad])
        Q = Q.copy()
        Q[bad] = fixed
        if not np.all(ok):
            k = int(bad[np.argmin(ok)])
            raise AnalysisError("the closed-form solution on the branch does not reproduce the "
                                f"pose to {arm.position_tolerance:.3g} {arm.linkage.length_unit} "
                                f"and {wrist.POSE_TOLERANCE:g} rad (a singular configuration)",
                                t=float(t[k]))
    return Q


def _polish_rows(arm, q, pose):
    q = q.copy()
    ok = np.zeros(len(q), dtype=bool)
    for _ in range(wrist.POLISH_STEPS):
        q = wrist.wrap_angles(wrist._polish(arm, q, pose))
        position, rotation = wrist.pose_errors(arm, q, pose)
        ok = (position <= arm.position_tolerance) & (rotation <= wrist.POSE_TOLERANCE)
        if np.all(ok):
            break
    return q, ok


def _label(arm, t, pose, q, k, cache):
    """The branch name of ``q`` at instant k, or ``solution i`` (index in ``kinacc branches``)."""
    name = wrist.names(arm, q[None])[0]
    if name is not None:
        return name
    from .position import Prescribed
    from .solution import distance

    if k not in cache:
        M = 1
        row = Prescribed(np.array([t[k]]), pose[k:k + 1], np.zeros((M, 6)), np.zeros((M, 6)),
                         np.zeros((M, 0)), np.zeros((M, 0)), np.zeros((M, 0)))
        cache[k] = wrist.closed_form(arm.problem, row) or []
    listing = cache[k]
    if not listing:
        return "none"
    index = min(range(len(listing)), key=lambda i: distance(arm.problem, listing[i].q, q))
    return f"solution {index}"
