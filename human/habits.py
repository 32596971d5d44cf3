"""A person's usual way of doing an intent: draws that repeat every habitual time.

A need is drawn afresh from the step's generator, or (with the simulator's
``habit_strength``) the person's usual way: :class:`UsualWay` gives every choice
of :func:`human.grounding.ground` (which slots, which admit substitutes, the
preference order of their (object, receptacle) pairs) from a hash of its own key
(the person's seed, the intent and the collaboration type; the slot, the
object's kind, the receptacle's kind and room) rather than from a generator's
position. The choices stay the same when the scene's state changes which pairs
are on offer (the favourite mug is taken whenever it is not already where it
goes, the next favourite otherwise), and carry to another scene as far as it
has the same kinds of things and places.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from pact_drake.world import Receptacle, SceneObject


class UsualWay:
    """Deterministic draws keyed by ``seed`` and each choice's identity."""

    def __init__(self, *seed: int | str) -> None:
        self.seed = "/".join(str(s) for s in seed)

    def uniform(self, *key: int | str) -> float:
        """A uniform draw in (0, 1), the same for the same key."""
        text = "/".join([self.seed, *(str(k) for k in key)]).encode()
        n = int.from_bytes(hashlib.blake2b(text, digest_size=8).digest(), "little")
        return (n + 0.5) / 2.0**64

    def gumbel(self, *key: int | str) -> float:
        """A standard Gumbel draw (for weighted sampling by Gumbel-top-k)."""
        return -math.log(-math.log(self.uniform(*key)))

    def pair_noise(self, slot: int, obj: SceneObject, target: Receptacle) -> float:
        """The usual preference noise of a slot's (object, receptacle) pair.

        Keyed by the object's kind and the receptacle's kind and room, so the
        same kinds are preferred in every scene that has them; the ids only
        break ties between objects or receptacles of one kind.
        """
        usual = self.gumbel("pair", slot, obj.kind, target.kind, target.room)
        return usual + 1e-3 * self.uniform("tie", slot, obj.id, target.id)

    def generator(self, *key: int | str) -> np.random.Generator:
        """A generator for the several draws of one keyed choice."""
        return np.random.default_rng(int(self.uniform(*key) * 2.0**63))
