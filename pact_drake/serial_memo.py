"""The serial form of immutable objects that are saved again and again.

A checkpoint after every step writes the whole history each time; the objects in it
are frozen, so each one's serial form is computed once. Entries are keyed by the
object's identity and hold the object, so an id that Python reuses never matches.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, TypeVar

T = TypeVar("T")


class SerialMemo:
    """``memo(objects, serialize)``: ``[serialize(o) for o in objects]``, each computed once
    per object; entries of objects no longer passed are dropped."""

    def __init__(self) -> None:
        self._done: dict[int, tuple[Any, Any]] = {}

    def __call__(self, objects: Iterable[T], serialize: Callable[[T], Any]) -> list[Any]:
        done: dict[int, tuple[Any, Any]] = {}
        out = []
        for o in objects:
            hit = self._done.get(id(o))
            if hit is None or hit[0] is not o:
                hit = (o, serialize(o))
            done[id(o)] = hit
            out.append(hit[1])
        self._done = done
        return out
