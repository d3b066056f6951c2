"""Paths of the data files shipped inside the distribution (schemas, MJCF scenes).

The repository keeps ``schemas/`` and ``scenes/`` at its top level; the build maps
them to the data packages ``primitives.schemas`` and ``primitives.scenes``, so they
are found through the installed package whatever the working directory is.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from primitives.exceptions import HarvestBTError


class ResourceNotFoundError(HarvestBTError):
    """A shipped data file does not exist."""

    def __init__(self, kind: str, name: str, available: list[str]) -> None:
        self.kind = kind
        self.name = name
        self.available = available
        super().__init__(f"{kind} '{name}' does not exist. Available: {available}")


def _root(package: str) -> Path:
    """Folder of a data package, installed or in a source checkout.

    Installed (wheel or editable), ``primitives.schemas`` and ``primitives.scenes`` are
    importable packages. When ``primitives`` is imported from a source checkout instead
    (e.g. ``python -m pytest`` in the repository puts the checkout first on
    ``sys.path``), they are not, and the folders sit beside the ``primitives`` folder.
    """
    try:
        return Path(str(resources.files(package)))
    except ModuleNotFoundError:
        folder = Path(__file__).resolve().parent.parent / package.rsplit(".", 1)[-1]
        if folder.is_dir():
            return folder
        raise


def schemas_dir() -> Path:
    """Folder holding the published JSON Schema files."""
    return _root("primitives.schemas")


def scenes_dir() -> Path:
    """Folder holding the MJCF scene files."""
    return _root("primitives.scenes")


def schema_path(name: str) -> Path:
    """Path of a published schema, e.g. ``schema_path("primitive.schema.json")``."""
    path = schemas_dir() / name
    if not path.is_file():
        available = sorted(p.name for p in schemas_dir().glob("*.json"))
        raise ResourceNotFoundError("schema", name, available)
    return path


def scene_path(relative: str) -> Path:
    """Path of a shipped MJCF file, e.g. ``scene_path("robot/robot.xml")``."""
    path = scenes_dir() / relative
    if not path.is_file():
        available = sorted(str(p.relative_to(scenes_dir())) for p in scenes_dir().rglob("*.xml"))
        raise ResourceNotFoundError("scene file", relative, available)
    return path
