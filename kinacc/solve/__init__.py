"""The solver: position, velocity and acceleration of a model, vectorised over samples.

* :mod:`.kinematics` — forward kinematics and pair screws over the link–pair graph;
* :mod:`.equations` — the constraint equations (pose, loops) and their batched rate solution
  ``J ω = V``, ``J α = A_R − L``;
* :mod:`.normal` — stacked normal equations, by a Cholesky factor vectorised over samples;
* :mod:`.position` — Newton iteration and the per-sample continuation along the motion (the
  reference, and the fallback where the batched one hands a sample over);
* :mod:`.batch` — the batched Newton continuation: every sample at once, the per-sample
  acceptance checked at each;
* :mod:`.mobility` — inputs against n − rank of the loop equations;
* :mod:`.solution` — a solution of the position equations and the distance between two;
* :mod:`.branch` — every solution at an instant (closed forms, else a seeded search), which
  one to follow;
* :mod:`.closed_forms` — planar and spherical four-bars, slider-cranks, loops in series;
* :mod:`.wrist` — closed-form inverse position of wrist-partitioned 6R arms;
* :mod:`.tracking` — following a wrist arm's branch from the closed-form solutions;
* :mod:`.tolerances` — every tolerance and iteration cap, with its reason.

Imports: :mod:`kinacc.model`, :mod:`kinacc.geometry`, :mod:`kinacc.core` — not
:mod:`kinacc.input` (the solver never reads a file).
"""
