"""A small hand-built scene catalog for the human/ tests (no YAML, no Drake)."""

from __future__ import annotations

from pact_drake.world import Box, Furniture, ObjectKind, Receptacle, Room, SceneCatalog, SceneObject

KINDS: dict[str, ObjectKind] = {
    k.kind: k
    for k in (
        ObjectKind("apple", "apple", "fruit", "sphere", (0.075, 0.075, 0.075), 0.15),
        ObjectKind("banana", "banana", "fruit", "box", (0.04, 0.19, 0.04), 0.07),
        ObjectKind("mug", "mug", "drinkware", "cylinder", (0.08, 0.08, 0.10), 0.3),
        ObjectKind("tumbler", "tumbler", "drinkware", "cylinder", (0.07, 0.07, 0.12), 0.2),
        ObjectKind("cracker_box", "cracker box", "food", "box", (0.06, 0.16, 0.21), 0.4),
        ObjectKind("cereal_box", "cereal box", "food", "box", (0.07, 0.19, 0.27), 0.5),
        ObjectKind("book", "book", "stationery", "box", (0.05, 0.15, 0.21), 0.45),
        ObjectKind("tv_remote", "tv remote", "electronics", "box", (0.05, 0.18, 0.025), 0.1),
    )
}


def _rec(rid: str, kind: str, room: str, x: float, y: float, z: float, furniture: str = ""):
    return Receptacle(
        id=rid,
        name=rid.replace("_", " "),
        room=room,
        furniture=furniture or rid,
        kind=kind,
        center=(x, y, z),
        extent=(0.6, 0.4),
    )


def small_catalog() -> SceneCatalog:
    """Kitchen (x 0..4) and living room (x 4..8), y 0..4."""
    receptacles = (
        _rec("counter_a", "counter", "kitchen", 1.0, 0.5, 0.9),
        _rec("counter_b", "counter", "kitchen", 2.5, 0.5, 0.9),
        _rec("table", "table", "kitchen", 2.0, 2.5, 0.75),
        _rec("kitchen_shelf", "shelf", "kitchen", 0.5, 3.5, 1.2),
        _rec("living_shelf", "shelf", "living", 7.5, 3.5, 1.2),
        _rec("sofa", "sofa", "living", 6.0, 1.0, 0.45),
        _rec("coffee_table", "coffee_table", "living", 6.0, 2.2, 0.45),
        _rec("wardrobe_top", "wardrobe_top", "living", 7.5, 0.5, 2.0),
    )
    furniture = tuple(
        Furniture(
            r.id,
            r.name,
            r.room,
            (Box((r.center[0], r.center[1], r.center[2] / 2), (0.6, 0.4, r.center[2])),),
        )
        for r in receptacles
    )
    objects = (
        SceneObject("apple_1", "red apple", "apple", "fruit", "table", (0.1, 0.0)),
        SceneObject("banana_1", "banana", "banana", "fruit", "counter_a", (0.1, 0.0)),
        SceneObject("mug_1", "red mug", "mug", "drinkware", "counter_a", (-0.15, 0.0)),
        SceneObject("tumbler_1", "tumbler", "tumbler", "drinkware", "kitchen_shelf"),
        SceneObject("cracker_1", "cracker box", "cracker_box", "food", "kitchen_shelf", (0.2, 0)),
        SceneObject("cereal_1", "cereal box", "cereal_box", "food", "counter_b"),
        SceneObject("book_1", "green book", "book", "stationery", "living_shelf"),
        SceneObject("book_2", "blue book", "book", "stationery", "wardrobe_top"),
        SceneObject("remote_1", "tv remote", "tv_remote", "electronics", "coffee_table"),
    )
    return SceneCatalog(
        name="small_test_scene",
        description="two rooms for human/ tests",
        rooms=(
            Room("kitchen", "kitchen", (0.0, 0.0), (4.0, 4.0)),
            Room("living", "living room", (4.0, 0.0), (8.0, 4.0)),
        ),
        walls=(),
        furniture=furniture,
        receptacles=receptacles,
        objects=objects,
        robot_start=(3.0, 2.0, 0.0),
        person_start=(4.5, 2.0, 0.0),
    )
