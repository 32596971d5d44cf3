"""pact_drake.serial_memo: each object's serial form made once, by identity."""

from dataclasses import dataclass

from pact_drake.serial_memo import SerialMemo


@dataclass(frozen=True)
class Item:
    value: int


def test_each_object_is_serialized_once_and_equal_objects_each_once():
    calls = []

    def serialize(item: Item) -> str:
        calls.append(item)
        return f"<{item.value}>"

    memo = SerialMemo()
    a, b, a_twin = Item(1), Item(2), Item(1)  # a_twin equals a but is another object
    assert memo([a, b], serialize) == ["<1>", "<2>"]
    assert memo([a, b, a_twin], serialize) == ["<1>", "<2>", "<1>"]
    assert [id(c) for c in calls] == [id(a), id(b), id(a_twin)]
    # Dropped once not passed: a comes back as a new computation.
    memo([b], serialize)
    memo([a, b], serialize)
    assert [id(c) for c in calls[3:]] == [id(a)]


def test_an_entry_under_a_reused_id_is_not_mistaken_for_the_new_object():
    memo = SerialMemo()
    old, new = Item(1), Item(7)
    memo._done[id(new)] = (old, "stale")  # as if ``old`` had had ``new``'s id
    assert memo([new], lambda i: i.value) == [7]
    assert memo._done == {id(new): (new, 7)}
