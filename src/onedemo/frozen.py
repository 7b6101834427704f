"""An immutable mapping that pickles: the read-only view every value object holds its mappings in.

:class:`FrozenMap` copies what it is given into a private dict and offers only the reading half of the mapping
protocol (at the speed of the dict's own methods and views, which are read-only), like
:class:`types.MappingProxyType`, but it also pickles (so values cross process boundaries, as the study's workers
under the ``spawn`` start method need) and compares equal to any mapping with the same items.
"""

from __future__ import annotations

from collections.abc import ItemsView, Iterable, Iterator, KeysView, Mapping, ValuesView
from typing import TypeVar, overload

K = TypeVar("K")
V = TypeVar("V")
T = TypeVar("T")


class FrozenMap(Mapping[K, V]):
    """A read-only copy of a mapping.

    Args:
        items: A mapping, or ``(key, value)`` pairs.
    """

    __slots__ = ("_items",)

    def __init__(self, items: Mapping[K, V] | Iterable[tuple[K, V]] = ()) -> None:
        self._items: dict[K, V] = dict(items)

    def __getitem__(self, key: K) -> V:
        return self._items[key]

    def __iter__(self) -> Iterator[K]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, key: object) -> bool:
        return key in self._items

    @overload
    def get(self, key: K, /) -> V | None: ...

    @overload
    def get(self, key: K, default: V | T, /) -> V | T: ...

    def get(self, key: K, default: object = None, /) -> object:  # noqa: D102 - Mapping.get at the dict's speed
        return self._items.get(key, default)

    def keys(self) -> KeysView[K]:  # noqa: D102 - the dict's own (read-only) views, not the Python-level mixins
        return self._items.keys()

    def values(self) -> ValuesView[V]:  # noqa: D102
        return self._items.values()

    def items(self) -> ItemsView[K, V]:  # noqa: D102
        return self._items.items()

    def __repr__(self) -> str:
        return f"FrozenMap({self._items!r})"

    def __reduce__(self) -> tuple[object, ...]:
        return (FrozenMap, (self._items,))
