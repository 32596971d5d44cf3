"""The person's memory retrieval: order and decay, checked analytically."""

from __future__ import annotations

import numpy as np
import pytest
from pact_drake.human.memory import Memory, MemoryConfig

from pact_drake.embedding import embed


def test_identical_items_rank_by_recency_with_exact_decay():
    mem = Memory()
    for hour in (9, 10, 11):
        mem.add(0, hour, "intent", f"x{hour}", "make a cup of coffee")
    got = mem.retrieve("make a cup of coffee", day=0, hour=12, kind="intent")
    assert [r.item.hour for r in got] == [11, 10, 9]
    # cosine 1 x 0.95^(hours back - 1)
    np.testing.assert_allclose([r.score for r in got], [1.0, 0.95, 0.95**2], rtol=1e-5)
    np.testing.assert_allclose([r.decay for r in got], [1.0, 0.95, 0.9025], rtol=1e-12)


def test_score_is_cosine_times_decay():
    mem = Memory()
    texts = ["wash the dishes", "read a book", "cook dinner"]
    for hour, text in zip((9, 12, 14), texts, strict=True):
        mem.add(3, hour, "intent", text, text)
    query = "clean the kitchen sink"
    vectors = embed([query, *texts])
    cos = vectors[1:] @ vectors[0]
    expected = cos * np.array([0.95**5, 0.95**2, 1.0])  # from hour 15
    got = {r.item.text: r.score for r in mem.retrieve(query, day=3, hour=15, kind="intent")}
    for text, e in zip(texts, expected, strict=True):
        assert got[text] == pytest.approx(float(e), rel=1e-5)
    order = [r.item.text for r in mem.retrieve(query, day=3, hour=15, kind="intent")]
    assert order == [texts[k] for k in np.argsort(-expected)]


def test_only_current_day_earlier_hours_and_top_k():
    mem = Memory(MemoryConfig(top_intents=2, top_tasks=1))
    mem.add(0, 9, "intent", "a", "read a book")
    mem.add(1, 9, "intent", "b", "read a book")
    mem.add(1, 10, "intent", "c", "read a novel")
    mem.add(1, 11, "intent", "d", "read a magazine")
    mem.add(1, 12, "intent", "e", "read a book")  # same hour as the query: not visible
    mem.add(1, 10, "task", "mug_1", "move the mug")
    mem.add(1, 10, "task", "book_1", "move the book")
    got = mem.retrieve("read a book", day=1, hour=12, kind="intent")
    assert len(got) == 2 and all(r.item.day == 1 and r.item.hour < 12 for r in got)
    assert "a" not in {r.item.key for r in got} and "e" not in {r.item.key for r in got}
    assert len(mem.retrieve("move the book", day=1, hour=12, kind="task")) == 1
    assert mem.retrieve("move the book", day=1, hour=12, kind="task")[0].item.key == "book_1"
    mem.forget_from(1, 11)
    assert {i.key for i in mem.items} == {"a", "b", "c", "mug_1", "book_1"}


def test_state_round_trip():
    mem = Memory()
    mem.add(2, 9, "intent", "nap", "take a nap")
    other = Memory(MemoryConfig(decay=0.5))
    other.load_state_dict(mem.state_dict())
    assert other.items == mem.items and other.config == mem.config


def test_state_after_adds_and_forgetting_is_every_item_as_it_is_now():
    """Items' checkpoint forms are made once each; the state is still the whole memory,
    after items are added and forgotten, and loads back to the same items."""
    from dataclasses import asdict

    mem = Memory()
    for hour in (9, 10, 11):
        mem.add(0, hour, "task", f"k{hour}", f"task at {hour}")
    first = mem.state_dict()
    mem.forget_from(0, 10)
    mem.add(0, 10, "intent", "again", "a new ten o'clock")
    state = mem.state_dict()
    assert state["items"] == [asdict(i) for i in mem.items]
    assert [i["key"] for i in state["items"]] == ["k9", "again"]
    assert [i["key"] for i in first["items"]] == ["k9", "k10", "k11"]  # not changed since
    other = Memory()
    other.load_state_dict(state)
    assert other.items == mem.items
