"""Golden fingerprints of the scenes the evaluation and the demo run on.

The evaluation/demo path generates ``generate(seed, cls, n_plants=1 or 3,
trusses_per_plant=1, plant_spacing=0.2)`` per class and the mixed row
``["easy", "moderate", "hard"]`` over 3 plants, and the demo's default row
(``default_scene``: 3 plants x 2 trusses, seeded mix). Behaviour-tree tuning runs
against exactly these scenes, so changes to the generator must leave them byte for
byte identical. Two fingerprints per scene:

- ``plants``: sha256 of the manifest JSON (sorted keys) and of the MJCF elements the
  generator adds (every ``plant*`` body and equality, serialised by ElementTree): what
  the generator decides, whatever happens to the robot's files;
- ``scene``: sha256 of the whole MJCF text and the manifest JSON; it also changes when
  the robot or greenhouse files change (then rerun ``--write`` if the change is meant).

Run ``python tests/golden/scene_fingerprints.py`` to print the current fingerprints,
``--write`` to rewrite ``scene_fingerprints.json`` (only when a change of these scenes
is intended and agreed).
"""

from __future__ import annotations

import hashlib
import json
import sys
import xml.etree.ElementTree as ET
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


def fingerprint(xml: str, manifest: dict[str, Any]) -> dict[str, str]:
    """The ``scene`` and ``plants`` fingerprints (sha256 hex) of one generated scene."""
    text = json.dumps(manifest, sort_keys=True).encode()
    whole = hashlib.sha256(xml.encode() + b"\0" + text).hexdigest()
    root = ET.fromstring(xml)
    parts = [
        ET.tostring(el)
        for section in ("worldbody", "equality")
        for parent in root.iter(section)
        for el in parent
        if el.get("name", "").startswith("plant")
    ]
    plants = hashlib.sha256(b"\0".join([text, *parts])).hexdigest()
    return {"plants": plants, "scene": whole}


def compute(keys: set[str] | None = None) -> dict[str, dict[str, str]]:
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
    for kind in ("plants", "scene"):
        changed = [k for k, v in prints.items() if golden.get(k, {}).get(kind) != v[kind]]
        print(f"{kind}: {len(changed)} of {len(prints)} scenes differ from {GOLDEN.name}")
        print("  " + " ".join(changed[:20]) + (" ..." if len(changed) > 20 else ""))
    sys.exit(1 if any(golden.get(k) != v for k, v in prints.items()) else 0)


if __name__ == "__main__":
    main()
