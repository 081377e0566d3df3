"""kinacc.core.record.frozen behaves as @dataclass(frozen=True), which it replaces for start-up time.

Each test builds the same class both ways and compares what a user of the class can see.
"""

from __future__ import annotations

import dataclasses
from dataclasses import FrozenInstanceError, dataclass, field

import pytest

from kinacc.core.record import frozen


def both(body, **options):
    """The class made by ``body`` (a function returning a fresh class), once with dataclass
    and once with frozen, same options."""
    reference = dataclass(frozen=True, **options)(body())
    ours = frozen(**options)(body()) if options else frozen(body())
    return reference, ours


def point():
    class Point:
        """A point."""

        x: float
        y: float = 0.0
        tags: dict = field(default_factory=dict)
        note: str = field(default="", repr=False, compare=False)

    return Point


@pytest.mark.parametrize("args, kwargs", [((1.0,), {}), ((1.0, 2.0), {}), ((), {"x": 3.0}),
                                          ((1.0,), {"tags": {"a": 1}, "note": "n"}),
                                          ((1.0, 2.0, {"b": 2}, "m"), {})])
def test_construction_repr_equality_and_hash_match_dataclass(args, kwargs):
    reference, ours = both(point)
    a, b = reference(*args, **kwargs), ours(*args, **kwargs)
    assert repr(a) == repr(b)
    assert dataclasses.asdict(a) == dataclasses.asdict(b)
    assert [f.name for f in dataclasses.fields(ours)] == ["x", "y", "tags", "note"]
    assert ours(*args, **kwargs) == b and not (ours(*args, **kwargs) != b)
    with pytest.raises(TypeError, match="unhashable type: 'dict'"):  # as with dataclass
        hash(a)
    with pytest.raises(TypeError, match="unhashable type: 'dict'"):
        hash(b)


def test_hash_is_the_dataclass_hash():
    def body():
        class Grid:
            """Hashable fields."""

            start: float
            stop: float
            intervals: int = 10
            label: str = field(default="", compare=False)

        return Grid

    reference, ours = both(body)
    assert hash(ours(0.0, 1.0, 5, "a")) == hash(reference(0.0, 1.0, 5, "b")) == hash((0.0, 1.0, 5))
    assert len({ours(0.0, 1.0), ours(0.0, 1.0, 10), ours(0.0, 2.0)}) == 2


def test_fields_excluded_from_compare_and_hash_are_ignored():
    _, ours = both(point)
    one, two = ours(1.0, note="first"), ours(1.0, note="second")
    assert one == two and one != ours(2.0) and ours(1.0) != (1.0, 0.0)


def test_default_factory_gives_each_instance_its_own_value():
    _, ours = both(point)
    a, b = ours(1.0), ours(1.0)
    assert a.tags == {} and a.tags is not b.tags


def test_assignment_and_deletion_raise_frozen_instance_error():
    _, ours = both(point)
    p = ours(1.0)
    with pytest.raises(FrozenInstanceError, match="cannot assign to field 'x'"):
        p.x = 2.0
    with pytest.raises(FrozenInstanceError):
        p.other = 2.0
    with pytest.raises(FrozenInstanceError, match="cannot delete field 'y'"):
        del p.y


def test_replace_works_and_runs_post_init():
    calls = []

    def body():
        class Derived:
            """Derives a value once, as Pair and Linkage do."""

            a: int
            b: int = 2

            def __post_init__(self):
                calls.append(self.a)
                object.__setattr__(self, "total", self.a + self.b)

        return Derived

    _, ours = both(body)
    d = ours(1)
    e = dataclasses.replace(d, b=10)
    assert (d.total, e.total, e.a, calls[-2:]) == (3, 11, 1, [1, 1])


@pytest.mark.parametrize("args, kwargs, message", [
    ((), {}, "missing required argument: 'x'"),
    ((1.0, 2.0, {}, "", 5), {}, "takes 4 positional arguments but 5 were given"),
    ((1.0,), {"z": 1}, "unexpected keyword argument 'z'"),
    ((1.0,), {"x": 1}, "multiple values for argument 'x'"),
])
def test_wrong_arguments_raise_type_error(args, kwargs, message):
    reference, ours = both(point)
    with pytest.raises(TypeError):
        reference(*args, **kwargs)
    with pytest.raises(TypeError, match=message):
        ours(*args, **kwargs)


def test_eq_false_keeps_identity_equality_and_hash():
    def body():
        class Jetlike:
            """Arrays: no field-wise equality."""

            value: object

        return Jetlike

    reference, ours = both(body, eq=False)
    a, b = ours([1]), ours([1])
    assert a != b and a == a and hash(a) == object.__hash__(a)
    assert "__eq__" not in ours.__dict__ and repr(a) == repr(reference([1])).replace(
        reference.__qualname__, ours.__qualname__)


def test_methods_of_the_class_are_kept():
    def body():
        class Custom:
            """Its own repr."""

            a: int

            def __repr__(self):
                return "custom"

        return Custom

    _, ours = both(body)
    assert repr(ours(1)) == "custom" and ours(1) == ours(1)


def test_unsupported_fields_are_refused():
    class KeywordOnly:
        """Keyword-only fields are not supported."""

        a: int = field(kw_only=True)

    with pytest.raises(TypeError, match="keyword-only"):
        frozen(KeywordOnly)


def test_a_class_without_docstring_is_described_by_its_fields_without_tokenize():
    """dataclass's own description would parse a signature with tokenize, compiling its regular
    expressions (~2 ms of start-up)."""
    import subprocess
    import sys

    code = ("import tokenize\nfrom kinacc.core.record import frozen\n"
            "@frozen\nclass Bare:\n    q: float\n    n: int = 0\n"
            "print(Bare.__doc__, Bare(1.0), tokenize._compile.cache_info().currsize)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.split("\n")[0] == "Bare(q, n) Bare(q=1.0, n=0) 0", out.stderr
