"""The one way the recorder turns objects into JSON text.

``json_text(obj)`` is ``json.dumps(plain(obj), sort_keys=True)``: the text a reader
compares with ``json.dumps(report_entry, sort_keys=True)``. Objects become plain JSON
values by, in order: ``to_json()`` (results, answers), pydantic ``model_dump(mode="json",
exclude_none=True)``, dataclass fields, numpy ``tolist()``; non-finite floats become
null so the text is strict JSON. A ``str`` is taken as JSON text already and kept
verbatim.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np

from primitives.exceptions import RecordingError


def plain(value: Any) -> Any:
    """``value`` as plain JSON values (dict, list, str, int, float, bool, None)."""
    if value is None or isinstance(value, str | bool | int):
        return value
    if isinstance(value, float | np.floating):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if hasattr(value, "to_json") and callable(value.to_json):
        out = value.to_json()
        return json.loads(out) if isinstance(out, str) else plain(out)
    if hasattr(value, "model_dump") and callable(value.model_dump):
        return plain(value.model_dump(mode="json", exclude_none=True))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if hasattr(value, "value") and isinstance(value.value, str | int):  # enums
        return value.value
    raise RecordingError(
        f"cannot turn a {type(value).__name__} into JSON; give a dict, a pydantic model, "
        "a dataclass or an object with to_json()",
        where="json",
    )


def json_text(value: Any) -> str:
    """The exact JSON text logged for ``value`` (sorted keys; a str is kept verbatim)."""
    if isinstance(value, str):
        return value
    return json.dumps(plain(value), sort_keys=True)
