"""The distribution lists every package folder (the flat layout lists them by hand)."""

from __future__ import annotations

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _config() -> dict:
    return tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))


def test_every_package_folder_is_listed():
    config = _config()
    listed = set(config["tool"]["setuptools"]["packages"])
    package_dir = config["tool"]["setuptools"].get("package-dir", {})
    found = set()
    for top in ("primitives", "harvest_bt"):
        for init in (REPO / top).rglob("__init__.py"):
            if "__pycache__" in init.parts:
                continue
            found.add(".".join(init.parent.relative_to(REPO).parts))
    for name, folder in package_dir.items():
        for init in (REPO / folder).rglob("__init__.py"):
            rel = init.parent.relative_to(REPO / folder).parts
            found.add(".".join((name, *rel)))
    missing = sorted(found - listed)
    assert missing == [], f"package folders missing from [tool.setuptools] packages: {missing}"


def test_listed_packages_exist():
    config = _config()
    package_dir = config["tool"]["setuptools"].get("package-dir", {})
    for name in config["tool"]["setuptools"]["packages"]:
        parent = next((p for p in package_dir if name == p or name.startswith(p + ".")), None)
        if parent is None:
            folder = Path(*name.split("."))
            init = REPO / folder / "__init__.py"
            assert init.is_file(), f"{name}: {folder}/__init__.py missing"
        else:
            # Data folders inside a mapped data package (scenes/robot, ...) need no __init__.py.
            rest = name[len(parent) :].lstrip(".").split(".") if name != parent else []
            folder = Path(package_dir[parent], *[r for r in rest if r])
            assert (REPO / folder).is_dir(), f"{name}: folder {folder} missing"


def test_every_data_folder_is_listed():
    """Sub-folders of the data packages (scenes/robot, ...) ship only when listed."""
    config = _config()
    listed = set(config["tool"]["setuptools"]["packages"])
    for name, folder in config["tool"]["setuptools"].get("package-dir", {}).items():
        for sub in (REPO / folder).iterdir():
            if sub.is_dir() and not sub.name.startswith((".", "_")):
                assert f"{name}.{sub.name}" in listed, f"{folder}/{sub.name} is not shipped"


def test_typed_markers_ship():
    for top in ("primitives", "harvest_bt"):
        assert (REPO / top / "py.typed").is_file()
