"""Named scenes: the demo's default row and fixed scene files with their manifests.

``default_scene(seed=0)``: three plants, two trusses each, a seeded mix of all three
difficulty classes (generated once per process and seed, then recompiled from the
cached MJCF, so later calls cost a compile).

``load_scene("default" | PATH)``: a named scene or an MJCF file; a ``manifest.json``
beside the file is read as its ground truth. ``scenes/default/scene.xml`` and its
manifest are the committed output of ``python -m harvest_bt.scene.library --write``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import fields
from functools import lru_cache
from pathlib import Path
from typing import Any

import mujoco

from harvest_bt.scene.generator import Scene, generate
from harvest_bt.scene.manifest import LeafTruth, Manifest, SceneError, TrussTruth
from primitives.resources import scenes_dir

DEFAULT_PLANTS = 3
DEFAULT_TRUSSES_PER_PLANT = 2
NAMED_SCENES = ("default",)


def _tuples(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def manifest_from_dict(raw: dict[str, Any]) -> Manifest:
    """Rebuild a :class:`Manifest` from :meth:`Manifest.to_dict` output."""
    try:
        trusses = tuple(
            TrussTruth(**{f.name: _tuples(t[f.name]) for f in fields(TrussTruth)})
            for t in raw["trusses"]
        )
        leaves = tuple(
            LeafTruth(**{f.name: _tuples(leaf[f.name]) for f in fields(LeafTruth)})
            for leaf in raw["leaves"]
        )
        return Manifest(
            seed=int(raw["seed"]),
            trusses=trusses,
            leaves=leaves,
            bin_centre=tuple(raw["bin_centre"]),
            camera=str(raw["camera"]),
            attempts=int(raw["attempts"]),
        )
    except (KeyError, TypeError) as exc:
        raise SceneError(f"manifest is malformed: {exc!r}") from exc


@lru_cache(maxsize=8)
def _default_cached(seed: int) -> tuple[str, Manifest]:
    scene = generate(
        seed, None, n_plants=DEFAULT_PLANTS, trusses_per_plant=DEFAULT_TRUSSES_PER_PLANT
    )
    return scene.xml, scene.manifest


def default_scene(seed: int = 0) -> Scene:
    """The demo's row: 3 plants x 2 trusses, a seeded mix of easy, moderate and hard."""
    xml, manifest = _default_cached(seed)
    return Scene(model=mujoco.MjModel.from_xml_string(xml), xml=xml, manifest=manifest)


def load_scene(name_or_path: str | Path) -> Scene:
    """Load a named scene (``"default"``) or an MJCF file.

    Args:
        name_or_path: A name from :data:`NAMED_SCENES` or a path to a scene XML; a
            ``manifest.json`` beside the file becomes the scene's manifest.

    Raises:
        SceneError: neither a known name nor an existing file, or a bad manifest.
    """
    if str(name_or_path) in NAMED_SCENES:
        return default_scene()
    path = Path(name_or_path)
    if not path.is_file():
        shipped = sorted(str(p.relative_to(scenes_dir())) for p in scenes_dir().glob("*/scene.xml"))
        raise SceneError(
            f"scene '{name_or_path}' is neither a named scene {list(NAMED_SCENES)} nor a "
            f"file. Shipped scene files: {shipped}"
        )
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise SceneError(f"{path}: does not compile: {exc}") from exc
    manifest = None
    manifest_path = path.parent / "manifest.json"
    if manifest_path.is_file():
        manifest = manifest_from_dict(json.loads(manifest_path.read_text()))
    return Scene(model=model, xml=path.read_text(), manifest=manifest)


def write_default(folder: Path | None = None) -> Path:
    """Write ``scenes/default/scene.xml`` and ``manifest.json`` (seed 0)."""
    folder = folder or scenes_dir() / "default"
    folder.mkdir(parents=True, exist_ok=True)
    scene = default_scene(0)
    (folder / "scene.xml").write_text(scene.xml)
    if scene.manifest is None:  # pragma: no cover - generate() always sets it
        raise SceneError("the default scene has no manifest")
    (folder / "manifest.json").write_text(json.dumps(scene.manifest.to_dict(), indent=1) + "\n")
    return folder / "scene.xml"


def main(argv: list[str] | None = None) -> int:
    """Write the fixed default scene files."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write scenes/default/")
    args = parser.parse_args(argv)
    if args.write:
        print(write_default())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
