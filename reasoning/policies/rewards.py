"""The paper's step-wise ask reward (appendix ASK-RL).

=========================  ===============
action / label             reward
=========================  ===============
NoAsk, query not needed    +1
Ask,   query needed        1 - c_ask
NoAsk, query needed        -1
Ask,   query not needed    -c_ask
=========================  ===============

Correct autonomous action is the best outcome, a needed question earns its
value less the query cost, a missed question is penalized hard and an
unnecessary one mildly.
"""

from __future__ import annotations


def ask_reward(asked: bool, needed: bool, c_ask: float) -> float:
    """Reward of one ask decision given whether the question was needed."""
    if asked:
        return 1.0 - c_ask if needed else -c_ask
    return -1.0 if needed else 1.0


def reward_table(c_ask: float) -> dict[tuple[bool, bool], float]:
    """All four entries keyed by ``(asked, needed)``."""
    return {(a, n): ask_reward(a, n, c_ask) for a in (False, True) for n in (False, True)}


def optimal_ask_threshold(c_ask: float) -> float:
    """P(needed | x) above which asking has the higher expected reward.

    E[R | ask] = p (1 - c) - (1 - p) c = p - c and E[R | skip] = (1 - p) - p
    = 1 - 2p, so asking is better iff p > (1 + c) / 3.
    """
    return (1.0 + c_ask) / 3.0
