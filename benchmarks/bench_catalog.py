"""Time scene loading (cold and cached) and the scene-rule check for every shipped scene."""

from __future__ import annotations

import time

from pact_drake.catalog import _load_scene_cached, list_scenes, load_object_kinds, load_scene
from pact_drake.scene_rules import check_scene


def main() -> None:
    kinds = load_object_kinds()
    for name in list_scenes():
        _load_scene_cached.cache_clear()
        t0 = time.perf_counter()
        catalog = load_scene(name)
        cold = time.perf_counter() - t0
        t0 = time.perf_counter()
        for _ in range(1000):
            load_scene(name)
        cached = (time.perf_counter() - t0) / 1000
        t0 = time.perf_counter()
        problems = check_scene(catalog, kinds)
        check = time.perf_counter() - t0
        print(f"{name:13s} load cold {cold * 1e3:6.1f} ms  cached {cached * 1e6:5.1f} us  "
              f"check_scene {check * 1e3:6.0f} ms  violations {len(problems)}")


if __name__ == "__main__":
    main()
