"""The model: what is analysed, as frozen objects (Pinocchio's ``Model``).

* :mod:`.linkage` — :class:`~.linkage.Linkage`: links joined by one-freedom pairs, one link
  fixed, the spanning tree and the loops of its graph;
* :mod:`.motion` — :class:`~.motion.Motion`: the time grid, the prescribed end-effector pose or
  driven pairs, the branch to follow;
* :mod:`.expression` — safe expressions of ``t`` with exact first and second derivatives (the
  grammar, its parser and the objects a motion holds);
* :mod:`.smoothness` — interval arithmetic on those expressions: a motion proved finite and
  twice differentiable between the samples, or its earliest singularity.

Every stage reads these; none changes them. Imports: :mod:`kinacc.geometry`,
:mod:`kinacc.core`.
"""
