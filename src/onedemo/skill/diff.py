r"""The sets Π+, Π− and Π= of a demonstrated skill (the paper's section 2.1, Table 1).

Between G_k (before the skill) and G_k+λ (after it): Π+ = Π(k+λ) \ Π(k) holds the triplets the skill made
true, Π− = Π(k) \ Π(k+λ) those it made false, and Π= = Π(k) ∩ Π(k+λ) the invariants. The three sets
partition every triplet seen at either instant. Π+ and Π− are the STRIPS add and delete lists.
"""

from __future__ import annotations

from collections.abc import Set
from dataclasses import dataclass

from onedemo.scene.network import Triplet


@dataclass(frozen=True)
class PiSets:
    """Π+, Π− and Π= of one segment."""

    plus: frozenset[Triplet]
    minus: frozenset[Triplet]
    same: frozenset[Triplet]

    @property
    def changed(self) -> frozenset[Triplet]:
        """Π+ ∪ Π−."""
        return self.plus | self.minus


def pi_sets(before: Set[Triplet], after: Set[Triplet]) -> PiSets:
    """Computes Π+, Π− and Π= from Π(k) and Π(k+λ)."""
    return PiSets(frozenset(after - before), frozenset(before - after), frozenset(before & after))
