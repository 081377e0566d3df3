"""Closed-form assemblies of the classic loops: planar four-bars, planar slider-cranks and
spherical four-bars, and linkages made of such loops taken one after another (a Watt six-bar:
two four-bars in series); registered in :data:`kinacc.solve.branch.CLOSED_FORMS`.

The loop is written from the link after the driven pair, so that the driven pair comes last,
and expanded as a product of exponentials about a reference configuration ``q = 0`` of the
open walk (Brockett; Murray, Li & Sastry §3.2):

    T_walk(q) = e^{ξ₁θ₁} e^{ξ₂θ₂} e^{ξ₃θ₃} e^{ξ_K θ_K} · T_walk(0) = I
    ⇒  e^{ξ₁θ₁} e^{ξ₂θ₂} e^{ξ₃θ₃} = g := T_walk(0)⁻¹ · e^{−ξ_K θ_K}

with ``ξ_j`` the signed screw of the j-th step in the walk's start frame at ``q = 0`` and ``θ_j``
its pair variable. Three unknowns against a known ``g`` are solved with the Paden–Kahan
subproblems (Murray, Li & Sastry §3.3):

* **planar RRR** (all axes parallel): a point ``p`` on axis 3 must reach ``g p``; rotation about
  axis 1 keeps its distance from axis 1, so ``θ₂`` puts ``p`` on a circle — circle ∩ circle,
  two solutions; then ``θ₁`` and ``θ₃`` by subproblem 1;
* **planar PRR** (one prismatic pair, rotated to the front by ``e^{X}e^{Y}e^{Z} = g ⇔
  e^{Y}e^{Z}e^{Ad(g⁻¹)X} = g``): ``p`` on the last axis, line ∩ circle, two solutions;
* **spherical RRR** (all axes through one point ``c``): ``p = c + s₃``, subproblem 2 (two
  intersecting axes), two solutions; ``θ₃`` by subproblem 1.

With several loops, a four-pair loop with exactly one pair known (driven, or found by an
earlier loop) is solved next, once per partial assembly, until every pair is known.

Every candidate is polished by one Newton solve of the full problem and kept only if it closes
the loop; if a candidate does not, the closed form declines (returns None) and the numeric
search runs instead, so a wrong closed form can never pass silently.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.record import frozen
from ..geometry.transform import invert, screw_motion_z
from .equations import Problem
from .kinematics import step_transform
from .position import Prescribed, newton
from .solution import DISTINCT, Solution, distance, wrap
from .tolerances import DEFAULT

#: Axes within this (sine of the angle, or distance / length scale) are parallel / concurrent.
GEOMETRY = 1e-9
#: A discriminant above −TANGENCY·(length)² is a double root (two assemblies that coincide).
TANGENCY = 1e-12
#: A polished candidate may move this far (weighted) from the closed form and still be it.
POLISH = 1e-6


@frozen
class Factor:
    """One step of the loop as an exponential ``F · Z(σ θ) · F⁻¹`` about its axis frame ``F``."""

    frame: np.ndarray  # (4, 4), z along the pair's axis, in the walk's start frame at q = 0
    kind: str
    pitch: float
    sign: int
    pair: int

    @property
    def direction(self) -> np.ndarray:
        """Unit axis (sliding direction) of the exponential, sign included, shape (3,)."""
        return self.sign * self.frame[:3, 2]

    @property
    def point(self) -> np.ndarray:
        return self.frame[:3, 3]

    def motion(self, theta: float) -> np.ndarray:
        """``e^{ξ θ}``, shape (4, 4)."""
        return self.frame @ screw_motion_z(self.kind, self.sign * theta, self.pitch) @ invert(self.frame)

    def moved(self, A2B: np.ndarray) -> "Factor":
        """The same exponential conjugated by ``A2B`` (its axis carried by ``A2B``)."""
        return Factor(A2B @ self.frame, self.kind, self.pitch, self.sign, self.pair)


def _apply(T, x):
    return T[:3, :3] @ x + T[:3, 3]


def loop_factors(linkage, loop, driven: int, value: float):
    """The four factors of ``loop`` written from the link after pair ``driven``, and ``g``
    (module docstring), with the driven pair at ``value``.

    Returns
    -------
    factors : list of Factor
        In walk order, the driven pair last.
    g : ndarray, shape (4, 4)
    """
    position = [s.pair for s in loop].index(driven)
    steps = loop[position + 1:] + loop[:position + 1]
    zero = np.zeros((1, len(linkage.pairs)))
    walk = np.eye(4)
    factors = []
    for step in steps:
        pair = linkage.pairs[step.pair]
        frame = walk @ (pair.before if step.sign > 0 else invert(pair.after))
        factors.append(Factor(frame, pair.kind, pair.pitch, step.sign, step.pair))
        walk = walk @ step_transform(linkage, step, zero)[0]
    g = invert(walk) @ factors[-1].motion(-value)
    return factors, g


# --- Paden–Kahan subproblems -------------------------------------------------------------
def rotation_to(f: Factor, x, y) -> float:
    """Subproblem 1: the angle about ``f``'s axis that carries point ``x`` to point ``y``."""
    s, c = f.direction, f.point
    a = (x - c) - np.dot(x - c, s) * s
    b = (y - c) - np.dot(y - c, s) * s
    return math.atan2(float(np.dot(s, np.cross(a, b))), float(np.dot(a, b)))


def _double_root(disc: float, scale2: float):
    """Square roots of a discriminant: [] if negative, one root at a tangency, else two."""
    if disc < -TANGENCY * scale2:
        return []
    if disc <= TANGENCY * scale2:
        return [0.0]
    root = math.sqrt(disc)
    return [root, -root]


def circle_circle(center1, r1, center2, r2, normal, scale):
    """Intersections of two coplanar circles (plane normal ``normal``), 0 to 2 points."""
    between = center2 - center1
    d = float(np.linalg.norm(between))
    if d <= GEOMETRY * scale:
        return []
    e = between / d
    along = (r1 * r1 - r2 * r2 + d * d) / (2 * d)
    roots = _double_root(r1 * r1 - along * along, scale * scale)
    side = np.cross(normal, e)
    return [center1 + along * e + h * side for h in roots]


def sphere_pair(f1: Factor, f2: Factor, center, p, q):
    """Subproblem 2: ``(θ₁, θ₂)`` with ``e^{ξ₁θ₁} e^{ξ₂θ₂} p = q`` for axes meeting at ``center``."""
    w1, w2 = f1.direction, f2.direction
    u, v = p - center, q - center
    c12 = float(np.dot(w1, w2))
    denominator = c12 * c12 - 1.0
    cross = np.cross(w1, w2)
    if abs(denominator) <= GEOMETRY:
        return None  # the two axes coincide: not a spherical four-bar in the usual sense
    alpha = (c12 * np.dot(w2, u) - np.dot(w1, v)) / denominator
    beta = (c12 * np.dot(w1, v) - np.dot(w2, u)) / denominator
    gamma2 = (np.dot(u, u) - alpha**2 - beta**2 - 2 * alpha * beta * c12) / np.dot(cross, cross)
    out = []
    for gamma in _double_root(float(gamma2), 1.0):
        z = center + alpha * w1 + beta * w2 + gamma * cross
        out.append((rotation_to(f1, z, q), rotation_to(f2, p, z)))
    return out


# --- the three cases ----------------------------------------------------------------------
def _off_axis_point(f: Factor, scale: float):
    helper = np.eye(3)[int(np.argmin(np.abs(f.direction)))]
    e = helper - np.dot(helper, f.direction) * f.direction
    return f.point + scale * e / np.linalg.norm(e)


def _last_angle(factors, thetas, g, scale):
    """``θ₃`` from ``e^{ξ₃θ₃} = e^{−ξ₂θ₂} e^{−ξ₁θ₁} g`` (subproblem 1 on an off-axis point)."""
    f1, f2, f3 = factors
    M = f2.motion(-thetas[1]) @ f1.motion(-thetas[0]) @ g
    x = _off_axis_point(f3, scale)
    return rotation_to(f3, x, _apply(M, x))


def planar_rrr(factors, g, normal, scale):
    f1, f2, f3 = factors
    p = f3.point
    y = _apply(g, p)

    def in_plane(x):
        return x - np.dot(x - p, normal) * normal

    c1, c2 = in_plane(f1.point), in_plane(f2.point)
    out = []
    for x in circle_circle(c2, float(np.linalg.norm(p - c2)), c1,
                           float(np.linalg.norm(in_plane(y) - c1)), normal, scale):
        t2 = rotation_to(f2, p, x)
        t1 = rotation_to(f1, x, y)
        out.append((t1, t2, _last_angle(factors, (t1, t2), g, scale)))
    return out


def planar_prr(factors, g, normal, scale):
    fp, fa, fb = factors
    p = fb.point
    y = _apply(g, p)
    u = fp.direction
    ca = fa.point - np.dot(fa.point - p, normal) * normal
    w = y - ca
    w = w - np.dot(w, normal) * normal
    radius2 = float(np.dot(p - ca, p - ca))
    b = float(np.dot(w, u))
    out = []
    for root in _double_root(b * b - float(np.dot(w, w)) + radius2, scale * scale):
        d = b + root
        ta = rotation_to(fa, p, y - d * u)
        out.append((d, ta, _last_angle(factors, (d, ta), g, scale)))
    return out


def _rotate_front(factors, g):
    """``e^{X}e^{Y}e^{Z} = g ⇔ e^{Y}e^{Z}e^{Ad(g⁻¹)X} = g``."""
    return factors[1:] + [factors[0].moved(invert(g))]


def classify(factors, scale):
    """``("spherical", center)``, ``("planar", normal)`` or None."""
    if any(f.kind == "H" for f in factors):
        return None
    revolute = [f for f in factors if f.kind == "R"]
    prismatic = [f for f in factors if f.kind == "P"]
    if len(revolute) < 3:
        return None
    normal = revolute[0].frame[:3, 2]
    parallel = all(np.linalg.norm(np.cross(f.frame[:3, 2], normal)) <= GEOMETRY for f in revolute)
    if parallel:
        if all(abs(np.dot(f.frame[:3, 2], normal)) <= GEOMETRY for f in prismatic):
            return "planar", normal
        return None
    if prismatic:
        return None
    # the point nearest to all four axes (least squares); concurrent if it lies on each
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for f in revolute:
        P = np.eye(3) - np.outer(f.frame[:3, 2], f.frame[:3, 2])
        A += P
        b += P @ f.point
    center = np.linalg.lstsq(A, b, rcond=None)[0]
    for f in revolute:
        s = f.frame[:3, 2]
        r = center - f.point
        if np.linalg.norm(r - np.dot(r, s) * s) > GEOMETRY * scale:
            return None
    return "spherical", center


def solve_loop(linkage, loop, driven: int, value: float, kinds=("planar", "spherical")):
    """Closed-form solutions of one four-pair loop with one pair known (module docstring).

    Returns
    -------
    list of dict of int → float
        The three other pairs' values, one dict per assembly; None if the loop is not of
        ``kinds`` (or not four pairs).
    """
    if len(loop) != 4:
        return None
    factors, g = loop_factors(linkage, loop, driven, value)
    scale = linkage.length_scale
    geometry = classify(factors, scale)
    if geometry is None or geometry[0] not in kinds:
        return None
    unknown = factors[:3]
    if sum(f.kind == "P" for f in unknown) > 1:
        return None  # two unknown slides (a Scotch yoke driven at a revolute): not handled
    if geometry[0] == "spherical":
        center = geometry[1]
        f1, f2, f3 = unknown
        pairs = sphere_pair(f1, f2, center, center + f3.direction,
                            _apply(g, center + f3.direction))
        if pairs is None:
            return None
        candidates = [(t1, t2, _last_angle(unknown, (t1, t2), g, 1.0)) for t1, t2 in pairs]
        order = unknown
    else:
        normal = geometry[1]
        order = list(unknown)
        while any(f.kind == "P" for f in order) and order[0].kind != "P":
            order = _rotate_front(order, g)
        solve = planar_prr if order[0].kind == "P" else planar_rrr
        candidates = solve(order, g, normal, scale)
    return [{f.pair: float(theta) for f, theta in zip(order, thetas)} for thetas in candidates]


def raw_assemblies(problem: Problem, prescribed: Prescribed, kinds=("planar", "spherical")):
    """The closed-form configurations before polishing, or None.

    Loops are solved one after another: each time a four-pair loop with exactly one pair known
    (driven, or found by an earlier loop) gives up to two values of its other three pairs, so a
    single four-bar has two assemblies and a Watt six-bar (two four-bars in series) four.

    Returns
    -------
    list of ndarray, shape (n,)
        All pair variables, driven ones included; None if some loop is not of ``kinds`` or the
        loops cannot be taken in such an order.
    """
    linkage = problem.linkage
    if not linkage.loops or any(c.kind != "loop" for c in problem.constraints):
        return None
    partial = [{i: float(v) for i, v in zip(problem.known, prescribed.q[0])}]
    remaining = list(linkage.loops)
    while remaining:
        known = set(partial[0])
        # a loop whose pairs are all known already is a consistency condition: the polish
        # (Newton on every loop) checks it
        remaining = [loop for loop in remaining if not all(s.pair in known for s in loop)]
        if not remaining:
            break
        ready = [loop for loop in remaining
                 if sum(s.pair in known for s in loop) == 1 and len(loop) == 4]
        if not ready:
            return None
        loop = ready[0]
        remaining.remove(loop)
        (driven,) = [s.pair for s in loop if s.pair in known]
        extended = []
        for values in partial:
            solved = solve_loop(linkage, loop, driven, values[driven], kinds)
            if solved is None:
                return None
            extended += [{**values, **more} for more in solved]
        partial = extended
        if not partial:
            return []
    if any(len(values) != len(linkage.pairs) for values in partial):
        return None  # pairs outside every loop (a dangling chain): not determined here
    return [np.array([values[j] for j in range(len(linkage.pairs))]) for values in partial]


def _solutions(problem, prescribed, kinds):
    raw = raw_assemblies(problem, prescribed, kinds)
    return None if raw is None else _polish(problem, prescribed, raw)


def _polish(problem, prescribed, candidates):
    """Newton from each candidate; None if any does not converge on the spot."""
    out = []
    for q in candidates:
        result = newton(problem, q, prescribed, DEFAULT)
        if not result.converged or distance(problem, result.q, q) > POLISH:
            return None  # the closed form is wrong for this linkage: let the search decide
        q = wrap(problem, result.q)
        condition = result.condition
        if problem.linkage.spherical:   # judged in the S joints' charts centred at q
            from .chart import chart_screws
            from .kinematics import pair_axes, pair_screws

            linkage = problem.linkage
            screws = pair_screws(linkage, pair_axes(linkage, q[None]))
            condition = float(problem.conditions(chart_screws(problem, q[None], screws))[0])
        if all(distance(problem, q, s.q) > DISTINCT for s in out):
            out.append(Solution(q, None, condition))
    out.sort(key=lambda s: tuple(np.round(s.q, 6)))
    return out


def planar_four_bars(problem: Problem, prescribed: Prescribed):
    """closed form: planar four-bar loops (circle and line intersections)"""
    return _solutions(problem, prescribed, ("planar",))


def spherical_four_bars(problem: Problem, prescribed: Prescribed):
    """closed form: spherical four-bar loops (Paden–Kahan subproblem 2)"""
    return _solutions(problem, prescribed, ("spherical",))
