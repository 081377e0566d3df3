"""Every tolerance and iteration cap of the solver, in one place, with the reason for its value.

Residuals are dimensionless: angular parts in rad, linear parts divided by the linkage's
length scale (:attr:`kinacc.model.linkage.Linkage.length_scale`), prismatic variables likewise.
"""

from __future__ import annotations

from ..core.record import frozen


@frozen
class Tolerances:
    """Solver settings.

    Attributes
    ----------
    position : float
        Newton stops when the weighted pose / loop-closure error is below this. 1e-12 is about
        a thousand ulps of the unit-scale quantities involved: reachable in double precision
        (Newton converges quadratically, so the last step usually lands near 1e-16), and tight
        enough that finite differences of positions can check velocities to ~1e-9.
    max_iterations : int
        Newton iterations per (sub-)step; quadratic convergence needs 3–5 from a predictor.
    max_step : float
        Largest accepted change of any pair variable (rad, or length / length scale) beyond the
        second-order predictor within one step; a larger one means the step may have jumped
        branch, so the interval is halved.
    max_bisections : int
        Halvings of one grid interval before giving up (2¹² sub-steps).
    condition : float
        cond(J) of the weighted rate equations above which a configuration is singular:
        velocities would be amplified by more than 10⁸ and lose half the digits.
    consistency : float
        Largest relative residual of least-squares rate equations (rank-deficient loops);
        above it the loop equations are inconsistent, which is an error, not a result.
    rank : float
        Singular values of the weighted loop equations below this fraction of the largest
        count as zero (mobility = pairs − rank). A rank lost structurally leaves singular values
        at the level of the position error (≤ 1e-12); one a configuration merely approaches is
        already reported as singular by ``condition`` (1e8), so 1e-9 sits between the two.
    branch_meet : float
        Two inverse solutions at one instant closer than this (rad, largest pair difference)
        are branches meeting: following the nearest solution cannot tell them apart there.
        Near a fold both their distance and the smallest singular value of J shrink like the
        square root of the distance to it, so 1e-3 flags cond(J) of order 10³ — far below
        ``max_step``, far above the closed form's rounding (~1e-8 even at a double root).
    """

    position: float = 1e-12
    max_iterations: int = 30
    max_step: float = 0.25
    max_bisections: int = 12
    condition: float = 1e8
    consistency: float = 1e-8
    rank: float = 1e-9
    branch_meet: float = 1e-3


DEFAULT = Tolerances()


#: Closed-form solutions reproduce the target pose to this many radians and, for positions,
#: to :data:`POSE_LENGTH_RELATIVE` times the linkage's length scale: ~1e4 ulps whatever the
#: unit or the size (a FANUC in mm, in nm or ×1e12 alike; an absolute 1e-9 refused the latter).
POSE_ANGLE = 1e-9
POSE_LENGTH_RELATIVE = 1e-12


def pose_position_tolerance(length_scale: float) -> float:
    """Largest accepted position error of a closed-form solution, file length units."""
    return POSE_LENGTH_RELATIVE * length_scale
