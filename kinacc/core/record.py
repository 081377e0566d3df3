"""Frozen dataclasses that cost no code generation at import time.

``@dataclass(frozen=True)`` writes the source of six methods per class (``__init__``,
``__repr__``, ``__eq__``, ``__hash__``, ``__setattr__``, ``__delattr__``) and compiles each
with :func:`exec`: about 0.6 ms a class on CPython 3.11, which for the ~30 model and solver
classes a ``kinacc compare`` run imports is some 17 ms of a 200 ms process. :func:`frozen`
makes the same class through ``dataclass(init=False, repr=False, eq=False)`` — which
compiles nothing but still records the fields, so ``dataclasses.fields``, ``replace`` and
``asdict`` work as before — and gives it those six methods as closures over the field list.

Behaviour is that of ``@dataclass(frozen=True)`` (with ``eq=False`` as there): positional or
keyword arguments with defaults and ``default_factory``, ``__post_init__``, a ``repr`` of the
fields with ``repr=True``, equality and hash over the fields with ``compare=True``, and
:class:`dataclasses.FrozenInstanceError` on assignment; methods the class defines itself are
kept. Not supported: ``init=False`` and keyword-only fields (refused when the class is made),
``InitVar`` pseudo-fields.
"""

from __future__ import annotations

from dataclasses import MISSING, FrozenInstanceError, dataclass, fields

__all__ = ["frozen"]


def frozen(cls=None, /, *, eq: bool = True):
    """Class decorator: ``@frozen`` is ``@dataclass(frozen=True)``, ``@frozen(eq=False)`` is
    ``@dataclass(frozen=True, eq=False)`` (module docstring)."""
    if cls is None:
        return lambda cls: _make(cls, eq)
    return _make(cls, eq)


def _make(cls, eq: bool):
    if not cls.__doc__:
        # dataclass would describe the class by inspect.signature(cls), which before our
        # __init__ exists means parsing object.__init__'s text signature with tokenize (whose
        # regular expressions take ~2 ms to compile); the field names say as much
        cls.__doc__ = f"{cls.__name__}({', '.join(cls.__dict__.get('__annotations__', {}))})"
    cls = dataclass(cls, init=False, repr=False, eq=False)
    every = fields(cls)
    if any(not f.init or f.kw_only for f in every):
        raise TypeError(f"@frozen {cls.__qualname__}: init=False and keyword-only fields are not "
                        "supported; use @dataclass")
    names = tuple(f.name for f in every)
    plan = tuple((f.name, f.default, f.default_factory) for f in every)
    shown = tuple(f.name for f in every if f.repr)
    compared = tuple(f.name for f in every if f.compare)
    hashed = tuple(f.name for f in every if (f.compare if f.hash is None else f.hash))
    post_init = getattr(cls, "__post_init__", None)
    count = len(plan)
    set_attribute = object.__setattr__

    def __init__(self, *args, **kwargs):
        if len(args) > count:
            raise TypeError(f"{cls.__qualname__}() takes {count} positional arguments but "
                            f"{len(args)} were given")
        for name, value in zip(names, args):
            set_attribute(self, name, value)
        for name, default, factory in plan[len(args):]:
            if name in kwargs:
                value = kwargs.pop(name)
            elif default is not MISSING:
                value = default
            elif factory is not MISSING:
                value = factory()
            else:
                raise TypeError(f"{cls.__qualname__}() missing required argument: '{name}'")
            set_attribute(self, name, value)
        if kwargs:
            name = next(iter(kwargs))
            problem = ("got multiple values for argument" if name in names
                       else "got an unexpected keyword argument")
            raise TypeError(f"{cls.__qualname__}() {problem} '{name}'")
        if post_init is not None:
            self.__post_init__()

    def __repr__(self):
        inner = ", ".join(f"{name}={getattr(self, name)!r}" for name in shown)
        return f"{type(self).__qualname__}({inner})"

    def __setattr__(self, name, value):
        if type(self) is cls or name in names:
            raise FrozenInstanceError(f"cannot assign to field {name!r}")
        super(cls, self).__setattr__(name, value)

    def __delattr__(self, name):
        if type(self) is cls or name in names:
            raise FrozenInstanceError(f"cannot delete field {name!r}")
        super(cls, self).__delattr__(name)

    methods = {"__init__": __init__, "__repr__": __repr__, "__setattr__": __setattr__,
               "__delattr__": __delattr__}
    if eq:
        def __eq__(self, other):
            if other.__class__ is self.__class__:
                return (tuple(getattr(self, name) for name in compared)
                        == tuple(getattr(other, name) for name in compared))
            return NotImplemented

        def __hash__(self):
            return hash(tuple(getattr(self, name) for name in hashed))

        methods.update(__eq__=__eq__, __hash__=__hash__)
    own = cls.__dict__
    for name in ("__setattr__", "__delattr__"):
        if name in own:
            raise TypeError(f"Cannot overwrite attribute {name} in class {cls.__name__}")
    explicit_hash = "__hash__" in own and not (own["__hash__"] is None and "__eq__" in own)
    for name, method in methods.items():
        if name == "__hash__" and explicit_hash or name != "__hash__" and name in own:
            continue  # a method of the class's own wins, as with dataclass
        method.__qualname__ = f"{cls.__qualname__}.{name}"
        setattr(cls, name, method)
    return cls
