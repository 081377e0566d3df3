"""Spatial algebra, vectorised over leading axes: nothing here knows a linkage.

* :mod:`.screw` — pair screws ``(s ; p × s)``, the Lie product, twists, accelerations of points;
* :mod:`.transform` — homogeneous transforms, DH factors, the screw exponential and logarithm;
* :mod:`.adams` — the Adams-style vector ``α# = α s + Ω_parent × ω s`` and ``E`` (``theory.md``).

Imports: numpy and :mod:`kinacc.core`.
"""
