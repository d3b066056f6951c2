"""Golden fingerprints of the scenes the evaluation and the demo run on.

The evaluation/demo path generates ``generate(seed, cls, n_plants=1 or 3,
trusses_per_plant=1, plant_spacing=0.2)`` per class and the mixed row
``["easy", "moderate", "hard"]`` over 3 plants, and the demo's default row
(``default_scene``: 3 plants x 2 trusses, seeded mix). Behaviour-tree tuning runs
against exactly these scenes, so changes to the generator must leave them byte for
byte identical: the fingerprint of a scene is the sha256 of its MJCF text and its
manifest as JSON (sorted keys).

Run ``python tests/golden/scene_fingerprints.py`` to print the current fingerprints,
``--write`` to rewrite ``scene_fingerprints.json`` (only when a change of these scenes
is intended and agreed).
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

GOLDEN = Path(__file__).with_name("scene_fingerprints.json")
SEEDS = range(20)
CLASSES = ("easy", "moderate", "hard")


def cases() -> Iterator[tuple[str, dict[str, Any]]]:
    """(key, keyword arguments of ``generate``) of every fingerprinted scene."""
    for seed in SEEDS:
        for cls in CLASSES:
            for n_plants in (1, 3):
                kwargs = {
                    "seed": seed,
                    "difficulty": cls,
                    "n_plants": n_plants,
                    "trusses_per_plant": 1,
                    "plant_spacing": 0.2,
                }
                yield f"{cls}/p{n_plants}/t1/s{seed}", kwargs
        mixed = {
            "seed": seed,
            "difficulty": list(CLASSES),
            "n_plants": 3,
            "trusses_per_plant": 1,
            "plant_spacing": 0.2,
        }
        yield f"mixed/p3/t1/s{seed}", mixed
    # The demo's default row (library.default_scene), seed 0 as the CLI uses it.
    yield "default/p3/t2/s0", {"seed": 0, "difficulty": None, "n_plants": 3, "trusses_per_plant": 2}


def fingerprint(xml: str, manifest: dict[str, Any]) -> str:
    """sha256 of the MJCF text and the manifest JSON (sorted keys)."""
    h = hashlib.sha256()
    h.update(xml.encode())
    h.update(b"\0")
    h.update(json.dumps(manifest, sort_keys=True).encode())
    return h.hexdigest()


def compute(keys: set[str] | None = None) -> dict[str, str]:
    """Fingerprints of the cases (all, or only ``keys``)."""
    from harvest_bt.scene import generate

    out = {}
    for key, kwargs in cases():
        if keys is not None and key not in keys:
            continue
        scene = generate(**kwargs)
        out[key] = fingerprint(scene.xml, scene.manifest.to_dict())
    return out


def main() -> None:
    """Print the fingerprints; ``--write`` stores them in the golden file."""
    prints = compute()
    if "--write" in sys.argv:
        GOLDEN.write_text(json.dumps(prints, indent=1, sort_keys=True) + "\n")
        print(f"wrote {len(prints)} fingerprints to {GOLDEN}")
        return
    golden = json.loads(GOLDEN.read_text()) if GOLDEN.exists() else {}
    changed = [k for k, v in prints.items() if golden.get(k) != v]
    print(f"{len(prints)} scenes, {len(changed)} differ from {GOLDEN.name}: {changed}")
    sys.exit(1 if changed else 0)


if __name__ == "__main__":
    main()
