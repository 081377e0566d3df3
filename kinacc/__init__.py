"""kinacc — kinematic analysis of spatial linkages with screw theory.

Position, velocity and acceleration analysis of serial and closed linkages, reporting the
relative joint accelerations beside the "Adams-style" ones that commercial multibody programs
(MSC Adams, SolidWorks Motion) print by default: ``|α#| = |d/dt|ground (ω s)|``, which differs
from the relative ``α = d/dt|parent ω`` by ``E = Ω_parent × ω s``, perpendicular to the axis.

A worked example (the FANUC-200iB of the published comparison, at t = 3.6 s)::

    >>> import kinacc
    >>> linkage, motion = kinacc.load("fanuc")        # a shipped example, or a path
    >>> result = kinacc.analyse(linkage, motion, at=[3.6])
    >>> [p.name for p in linkage.pairs]
    ['0-1', '1-2', '2-3', '3-4', '4-5', '5-6']
    >>> print(result.qdd.round(6))                     # relative α, rad/s², shape (1, 6)
    [[-0.030509  0.147541 -0.232875  0.01955   0.011732 -0.074303]]
    >>> print(result.adams_magnitude.round(6))         # what Adams prints: |α#|
    [[0.030509 0.148144 0.232889 0.032983 0.024891 0.074303]]

The library follows Pinocchio's Model/Data split: :func:`load` gives the model (a frozen
:class:`~kinacc.model.linkage.Linkage` and :class:`~kinacc.model.motion.Motion`), the
analysis returns its data (a :class:`Result` of arrays over the samples).

* :func:`load` — read a linkage file (or a shipped example by name, or a URDF and its motion);
* :func:`analyse` — the full pipeline → :class:`Result` (``t``, ``q``, ``qd``, ``qdd``,
  ``screws``, ``adams``; derived: ``axes``, ``difference``, ``twists``, ``condition``, …);
* :func:`branches` — every solution of the position equations at an instant;
* :func:`check` — the analysis double-checked by independent routes (``kinacc check``).

Units are SI-with-radians for angles and the file's own length unit for lengths; every vector
is in the ground frame. The package is layered along the data flow, each layer importing only
from those below it (``docs/library.md``)::

    cli  →  report  →  derive | verify  →  analysis  →  input | solve  →  model  →  geometry  →  core
"""

__version__ = "0.2.0"

__all__ = ["Result", "analyse", "branches", "check", "load"]


def load(source, motion=None, given=None):
    """Read a linkage file: a path, or a shipped example's name as ``kinacc examples`` lists
    it (``"fanuc"``, ``"four-bar"``, ``"puma560"``, …); or a URDF (``"robot.urdf"``) with
    ``motion``, the linkage file holding its motion (``docs/urdf.md``). ``given`` maps names
    of the file's ``parameters:`` to values (``{"crank": 50}``, ``{"crank": "5 cm"}``), as
    ``--set`` does.

    Returns ``(linkage, motion)``; raises :class:`~kinacc.core.errors.InputError` naming the
    file, line and key of anything wrong. See :func:`kinacc.analysis.load`.
    """
    from .analysis import load as _load

    return _load(source, motion, given)


def analyse(linkage, motion, at=None, intervals=None, **options):
    """Run the full analysis and return a :class:`Result`.

    ``at``: the instants to report (s; exact, on or off the grid), default every grid instant;
    ``intervals`` overrides the motion's grid; ``branch``, ``allow_branch_switch``, ``tol`` and
    ``progress`` as in :func:`kinacc.analysis.analyse`. Raises
    :class:`~kinacc.core.errors.AnalysisError` (cannot assemble, singular configuration) naming
    the instant.
    """
    from .analysis import analyse as _analyse

    return _analyse(linkage, motion, at=at, intervals=intervals, **options)


def branches(linkage, motion, at=None):
    """Every solution of the position equations at instant ``at`` (default: the start) as a
    dict (``solutions``: index, name, positions, condition number; ``selected``: the one the
    motion's branch is in). See :func:`kinacc.analysis.branches`."""
    from .analysis import branches as _branches

    return _branches(linkage, motion, at=at)


def check(linkage, motion, intervals=None, samples=None):
    """Run the analysis and double-check it by independent routes; returns a
    :class:`~kinacc.verify.check.Verification` (``passed``, ``checks``, ``failed``). See
    :func:`kinacc.verify.check.verify`."""
    from .verify.check import DEFAULT_SAMPLES, verify

    return verify(linkage, motion, intervals=intervals,
                  samples=DEFAULT_SAMPLES if samples is None else samples)


def __getattr__(name):
    """``kinacc.Result`` without importing numpy and the solver at ``import kinacc``."""
    if name == "Result":
        from .analysis import Result

        return Result
    raise AttributeError(f"module 'kinacc' has no attribute {name!r}")
