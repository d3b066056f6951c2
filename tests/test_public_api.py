"""Every name a package exports exists (mink once exported names that did not)."""

from __future__ import annotations

import importlib

import pytest

PACKAGES = ["primitives", "primitives.models", "harvest_bt"]


@pytest.mark.parametrize("package", PACKAGES)
def test_every_exported_name_exists(package):
    module = importlib.import_module(package)
    assert module.__all__, f"{package}.__all__ is empty"
    assert len(set(module.__all__)) == len(module.__all__), f"{package}.__all__ has duplicates"
    missing = [name for name in module.__all__ if not hasattr(module, name)]
    assert missing == [], f"{package}.__all__ names missing attributes: {missing}"


@pytest.mark.parametrize("package", PACKAGES)
def test_star_import_works(package):
    namespace: dict[str, object] = {}
    exec(f"from {package} import *", namespace)  # noqa: S102 - the point of the test
    module = importlib.import_module(package)
    assert set(module.__all__) <= set(namespace)


def test_versions_agree():
    import harvest_bt
    import primitives

    assert harvest_bt.__version__ == primitives.__version__
