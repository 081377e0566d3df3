"""The variants of a design study (``kinacc sweep``): ``--vary`` values of named parameters.

``--vary NAME=SPEC`` gives the values of one parameter of the file
(:mod:`kinacc.input.parameters`); each value may carry a unit (``30mm``, ``3 cm``):

* ``LOW:HIGH:STEP`` — ``LOW, LOW + STEP, …`` up to ``HIGH`` (included when it is on the step,
  to 1e-9 of a step): ``30:50:5`` is 30, 35, 40, 45, 50; each value is ``LOW + k·STEP`` rounded
  to 12 digits below the step's leading digit, so that ``0:1:0.1`` gives 0.3 (not
  0.30000000000000004) and the values read as typed;
* ``V1,V2,…`` — these values;
* ``LOW:HIGH`` — a range, for ``--samples N`` only.

Without ``--samples`` the variants are the grid of all combinations, the last ``--vary``
changing fastest. With ``--samples N`` they are N draws, each parameter independently: uniform
in ``LOW:HIGH`` (a grid or a list: one of its values, uniformly), from numpy's PCG64 generator
seeded with ``--seed`` (default 0), so that a study can be repeated exactly.
"""

from __future__ import annotations

import itertools
import math

from ..core.errors import InputError
from ..core.record import frozen
from .parameters import given_value
from .source import clip, suggest

#: Largest number of variants of one study (grid or draws).
MAX_VARIANTS = 1_000_000


@frozen
class Vary:
    """The values one parameter takes: ``values`` (a list or a stepped range), or ``low``..
    ``high`` (a range for random draws); in the file's units."""

    name: str
    values: tuple = ()
    low: float | None = None
    high: float | None = None


def parse_vary(text: str, parameters: dict, units, file=None) -> Vary:
    """One ``--vary NAME=SPEC`` value (module docstring).

    Parameters
    ----------
    text : str
    parameters : dict of str → Parameter
        The file's (:func:`kinacc.input.loader.file_parameters`).
    units : Units

    Raises
    ------
    InputError
        Not NAME=SPEC, an unknown or derived parameter (with the nearest name), a value of the
        wrong unit (these name ``file``), an empty range (HIGH below LOW, a step of 0 or
        less), an empty list entry (these are about the option alone).
    """
    name, sep, spec = str(text).partition("=")
    name, spec = name.strip(), spec.strip()
    shown = f"--vary {clip(text)}"
    if not sep or not name or not spec:
        raise InputError(f"{shown}: expected NAME=LOW:HIGH:STEP or NAME=V1,V2,…, "
                         "e.g. --vary crank=30:50:5")
    if name not in parameters:
        hint = (suggest(name, tuple(parameters)) if parameters
                else " (it declares no 'parameters:')")
        raise InputError(f"{shown}: the file has no parameter '{clip(name)}'{hint}", file=file)

    def value(item: str) -> float:
        try:
            return given_value(name, item.strip(), parameters[name], units, file)
        except InputError as error:  # name the --vary, not a --set
            message = error.args[0].split(": ", 1)[1] if ": " in error.args[0] else error.args[0]
            raise InputError(f"{shown}: {message}", file=file) from None

    if ":" in spec:
        pieces = spec.split(":")
        if len(pieces) not in (2, 3) or not all(p.strip() for p in pieces):
            raise InputError(f"{shown}: a range is LOW:HIGH:STEP (or LOW:HIGH with --samples)")
        low, high = value(pieces[0]), value(pieces[1])
        if not high >= low:
            raise InputError(f"{shown}: the range is empty (HIGH {high:g} is below LOW {low:g})")
        if len(pieces) == 2:
            return Vary(name, (), low, high)
        step = value(pieces[2])
        if not step > 0:
            raise InputError(f"{shown}: the range is empty (the step must be above 0; got "
                             f"{step:g})")
        count = int((high - low) / step + 1e-9) + 1
        if count > MAX_VARIANTS:
            raise InputError(f"{shown}: {count} values is more than the limit of {MAX_VARIANTS}")
        digits = 12 - math.floor(math.log10(step))
        return Vary(name, tuple(round(low + k * step, digits) for k in range(count)), low, high)
    items = [item for item in spec.split(",")]
    if not all(item.strip() for item in items):
        raise InputError(f"{shown}: an empty value in the list")
    return Vary(name, tuple(value(item) for item in items))


def variants(varies, samples: int | None = None, seed: int = 0) -> list:
    """The variants: a list of {name: value} (module docstring).

    Raises
    ------
    InputError
        A name varied twice; a ``LOW:HIGH`` range without ``--samples``; more than
        :data:`MAX_VARIANTS` variants.
    """
    names = [v.name for v in varies]
    for name in names:
        if names.count(name) > 1:
            raise InputError(f"--vary {name} is given {names.count(name)} times; give it once")
    if samples is None:
        for vary in varies:
            if not vary.values:
                raise InputError(f"--vary {vary.name}={vary.low:g}:{vary.high:g} has no step: "
                                 "give LOW:HIGH:STEP, or draw from the range with --samples N")
        count = 1
        for vary in varies:
            count *= len(vary.values)
        if count > MAX_VARIANTS:
            raise InputError(f"the grid has {count} variants, more than the limit of "
                             f"{MAX_VARIANTS}; use fewer values or --samples N")
        return [dict(zip(names, combination))
                for combination in itertools.product(*(v.values for v in varies))]
    if samples > MAX_VARIANTS:
        raise InputError(f"--samples {samples} is more than the limit of {MAX_VARIANTS}")
    import numpy as np

    generator = np.random.Generator(np.random.PCG64(seed))
    columns = []
    for vary in varies:
        if vary.values:
            columns.append([vary.values[k] for k in generator.integers(0, len(vary.values),
                                                                       samples)])
        else:
            columns.append(generator.uniform(vary.low, vary.high, samples).tolist())
    return [dict(zip(names, row)) for row in zip(*columns)]
