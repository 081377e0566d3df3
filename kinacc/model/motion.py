"""What moves: the time grid, the end-effector pose or the driven pairs, and the branch.

A motion is given either as the end-effector pose as functions of ``t`` (inverse analysis of a
serial arm) or as the variables of the driven pairs (a closed linkage's inputs, or every pair
of a serial arm for forward analysis). Expressions are evaluated with exact first and second
derivatives (:mod:`kinacc.model.expression`), so the velocity and acceleration states the solver is asked
to match are exact:

* end-effector: ``V = (ω ; ṗ − ω × p)`` and ``A_R = (α ; a_O − ω × v_O)``
  (``theory.md``, conventions), with ``a_O = p̈ − α × p − ω × (ω × p)``;
* orientation as three Euler angles ``R = R_1(φ_1) R_2(φ_2) R_3(φ_3)`` about moving axes:
  ``ω = Σ_k φ̇_k a_k`` and ``α = Σ_k φ̈_k a_k + Σ_{j<k} φ̇_j a_j × φ̇_k a_k``, with ``a_k`` the
  k-th rotation axis in the ground frame (the Lie-screw structure, for angular velocities);
* orientation as an angle ``φ(t)`` about a fixed unit axis ``u``: ``R = exp(φ [u])``,
  ``ω = u φ̇`` and ``α = u φ̈`` (one rotation about a fixed axis: no Lie-product term);
* partial tasks (:class:`PoseMotion`): the tool point's position only, or with the direction of
  the tool's z axis (:class:`DirectionTarget`), the orientation (or the spin) left free.
"""

from __future__ import annotations

from dataclasses import field

import numpy as np

from ..core.errors import AnalysisError
from ..core.record import frozen
from ..geometry.screw import reduced_acceleration, velocity_state
from ..geometry.transform import (
    ELEMENTARY_ROTATION,
    from_rotation_translation,
    rotation_about_axis,
)
from .expression import EvaluationError, Expression

_UNIT = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}


@frozen
class TimeGrid:
    """``intervals`` equal intervals from ``start`` to ``stop`` (``intervals + 1`` samples)."""

    start: float
    stop: float
    intervals: int

    def times(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.intervals + 1)

    def contains(self, t: float) -> bool:
        span = abs(self.stop - self.start)
        return self.start - 1e-12 * span <= t <= self.stop + 1e-12 * span


@frozen
class Scaled:
    """An expression of ``t`` and the factor that turns its value into SI-with-radians."""

    expression: Expression
    factor: float = 1.0

    def jet(self, t):
        """Value, first and second derivative, each of shape ``t.shape``.

        Raises
        ------
        AnalysisError
            Where the expression is undefined, naming the first such instant.
        """
        t = np.asarray(t, dtype=float)
        try:
            jet = self.expression.jet(t)
        except EvaluationError as error:
            instant = float(t.reshape(-1)[error.index])
            raise AnalysisError(f"motion expression '{self.expression.source}' is undefined "
                                f"({error.reason})", t=instant) from None
        f = self.factor
        return (np.broadcast_to(jet.value * f, t.shape), np.broadcast_to(jet.d1 * f, t.shape),
                np.broadcast_to(jet.d2 * f, t.shape))


@frozen
class ConstantOrientation:
    """A constant rotation matrix ``R`` (ω = α = 0)."""

    matrix: np.ndarray

    def evaluate(self, t):
        N = np.shape(t)[0]
        zero = np.zeros((N, 3))
        return np.broadcast_to(self.matrix, (N, 3, 3)), zero, zero


@frozen
class EulerOrientation:
    """``R = R_a1(φ1) · R_a2(φ2) · R_a3(φ3)``, angles as expressions of t.

    Roll-pitch-yaw (fixed X, Y, Z) is ``axes="zyx"`` with angles ``(yaw, pitch, roll)``.
    """

    axes: str
    angles: tuple

    def evaluate(self, t):
        """Rotation, angular velocity and angular acceleration (module docstring).

        Returns
        -------
        R : ndarray, shape (N, 3, 3)
        omega, alpha : ndarray, shape (N, 3)
        """
        N = np.shape(t)[0]
        R = np.broadcast_to(np.eye(3), (N, 3, 3))
        omega = np.zeros((N, 3))
        alpha = np.zeros((N, 3))
        for axis, angle in zip(self.axes, self.angles):
            phi, phi_d, phi_dd = angle.jet(t)
            a = R @ _UNIT[axis]                      # this rotation's axis, ground frame
            rate = phi_d[:, None] * a
            alpha = alpha + phi_dd[:, None] * a + np.cross(omega, rate)
            omega = omega + rate
            R = R @ ELEMENTARY_ROTATION[axis](phi)
        return R, omega, alpha


@frozen
class AxisAngleOrientation:
    """``R = exp(φ(t) [u])``: a rotation by the angle expression ``φ`` about the fixed unit
    axis ``u`` (ground frame); ``ω = u φ̇``, ``α = u φ̈``."""

    axis: np.ndarray
    angle: Scaled

    def evaluate(self, t):
        """Rotation, angular velocity and angular acceleration, shapes (N, 3, 3), (N, 3), (N, 3)."""
        phi, phi_d, phi_dd = self.angle.jet(np.asarray(t, dtype=float))
        R = rotation_about_axis(self.axis, phi)
        return R, phi_d[:, None] * self.axis, phi_dd[:, None] * self.axis


@frozen
class DirectionTarget:
    """A tool direction as functions of time: ``z* = d / |d|`` of the vector ``d(t)`` (three
    :class:`Scaled`), with its exact derivatives. With ``n = |d|``:

    ``ż* = (ḋ − z* (z*·ḋ)) / n`` and ``z̈* = (d̈ − n̈ z* − 2 ṅ ż*) / n``, where ``ṅ = z*·ḋ``
    and ``n̈ = ż*·ḋ + z*·d̈`` (from ``d = n z*`` differentiated twice).
    """

    vector: tuple  # three Scaled

    def evaluate(self, t):
        """``z*``, ``ż*``, ``z̈*``, each of shape (N, 3).

        Raises
        ------
        AnalysisError
            Where ``d`` vanishes (no direction), naming the first such instant.
        """
        jets = [c.jet(t) for c in self.vector]
        d, d_d, d_dd = (np.stack([j[k] for j in jets], axis=-1) for k in range(3))
        n = np.linalg.norm(d, axis=-1)
        bad = np.flatnonzero(~(n > 0.0))
        if bad.size:
            raise AnalysisError("the tool direction vector is zero here: it gives no direction",
                                t=float(np.asarray(t).reshape(-1)[bad[0]]))
        z = d / n[:, None]
        n_d = np.einsum("ni,ni->n", z, d_d)
        z_d = (d_d - z * n_d[:, None]) / n[:, None]
        n_dd = np.einsum("ni,ni->n", z_d, d_d) + np.einsum("ni,ni->n", z, d_dd)
        z_dd = (d_dd - n_dd[:, None] * z - 2.0 * n_d[:, None] * z_d) / n[:, None]
        return z, z_d, z_dd


#: What an end-effector motion prescribes: the full pose (6 equations), the tool point's
#: position only (3), or the position and the direction of the tool's z axis (5: the spin
#: about the axis is free).
TASKS = ("pose", "position", "direction")


@frozen
class PoseMotion:
    """End-effector motion as functions of time: the tool point ``p(t)`` and either the
    orientation ``R(t)`` (a pose), nothing more (a position task), or the direction ``z*(t)``
    of the tool's z axis (a position-and-direction task, 5-axis machining)."""

    position: tuple  # three Scaled
    orientation: object = None  # ConstantOrientation | EulerOrientation | AxisAngleOrientation
    direction: DirectionTarget | None = None

    @property
    def task(self) -> str:
        """One of :data:`TASKS`."""
        if self.orientation is not None:
            return "pose"
        return "position" if self.direction is None else "direction"

    def evaluate(self, t):
        """Target transform and the right-hand sides of the task's velocity and acceleration
        equations at ``t``.

        Parameters
        ----------
        t : ndarray, shape (N,)

        Returns
        -------
        T : ndarray, shape (N, 4, 4)
            ``ground2end_effector``; for a position task its rotation is the identity (unused),
            for a direction task its z column is ``z*`` (the other two unused).
        V, A : ndarray, shape (N, 6)
            Pose: ``V = (ω ; v_O)`` and ``A = A_R = (α ; a_O − ω × v_O)``, ground frame.
            Position: ``V = (0 ; ṗ)``, ``A = (0 ; p̈)``. Direction: ``V = (ż* ; ṗ)``,
            ``A = (z̈* ; p̈)`` (the task rows of :func:`kinacc.solve.equations.task_rows`).
        """
        t = np.asarray(t, dtype=float)
        jets = [c.jet(t) for c in self.position]
        p, p_d, p_dd = (np.stack([j[k] for j in jets], axis=-1) for k in range(3))
        if self.orientation is not None:
            R, omega, alpha = self.orientation.evaluate(t)
            T = from_rotation_translation(R, p)
            return T, velocity_state(omega, p_d, p), reduced_acceleration(omega, p_d, alpha,
                                                                           p_dd, p)
        N = t.shape[0]
        zero = np.zeros((N, 3))
        R = np.broadcast_to(np.eye(3), (N, 3, 3)).copy()
        if self.direction is None:
            return (from_rotation_translation(R, p), np.concatenate([zero, p_d], axis=-1),
                    np.concatenate([zero, p_dd], axis=-1))
        z, z_d, z_dd = self.direction.evaluate(t)
        R[:, :, 2] = z
        return (from_rotation_translation(R, p), np.concatenate([z_d, p_d], axis=-1),
                np.concatenate([z_dd, p_dd], axis=-1))


@frozen
class Branch:
    """Which solution of the position equations to follow.

    ``near`` maps pair index → value (SI-with-radians): the solution the motion starts nearest
    to (Newton starts there). ``index`` picks a solution from the enumerated list and ``name``
    a named one (see ``kinacc branches``). With none given, solution 0 is followed.
    """

    near: dict = field(default_factory=dict)
    index: int | None = None
    name: str | None = None


@frozen
class Motion:
    """The time grid, what is prescribed on it, and the branch.

    Attributes
    ----------
    grid : TimeGrid
    pose : PoseMotion or None
        End-effector pose (inverse analysis); None when only pairs are driven.
    inputs : dict of int → Scaled
        Driven pairs by index, variables in SI-with-radians after scaling.
    branch : Branch
    lines : dict of str → int
        Line of a key in the file (``"motion.inputs"``), for errors found during analysis.
    """

    grid: TimeGrid
    pose: PoseMotion | None
    inputs: dict
    branch: Branch = field(default_factory=Branch)
    lines: dict = field(default_factory=dict)

    def input_jets(self, t):
        """Values, rates and accelerations of the driven pairs, each (N, k) in index order."""
        t = np.asarray(t, dtype=float)
        order = sorted(self.inputs)
        if not order:
            empty = np.zeros((t.shape[0], 0))
            return empty, empty, empty
        jets = [self.inputs[i].jet(t) for i in order]
        return tuple(np.stack([j[k] for j in jets], axis=-1) for k in range(3))
