"""Reading a command file's bytes into one JSON value, rejecting anything ambiguous.

Rules (each broken rule is an :class:`~primitives.exceptions.UnreadableCommandFileError`,
exit code 2, with the line and column where there is one):

- at most :data:`MAX_FILE_BYTES` (10 MiB);
- UTF-8; a UTF-8 byte-order mark at the start is accepted and skipped (RFC 8259 lets a
  reader ignore it, and some editors write one); UTF-16/32 are rejected;
- not empty (whitespace only counts as empty);
- exactly one JSON value (no trailing second document), strict RFC 8259 syntax:
  ``NaN``, ``Infinity`` and ``-Infinity`` are not JSON and are rejected;
- no object with the same key twice (which value would count is ambiguous);
- nested at most :data:`MAX_DEPTH` arrays/objects deep.

Numbers that overflow a 64-bit float (``1e400``) are read as infinity and then rejected
by validation, with their JSON path (exit code 1).
"""

from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path
from typing import Any

from primitives.exceptions import UnreadableCommandFileError
from primitives.issues import Issue

#: Largest command file read [bytes] (10 MiB, about 50 000 primitives).
MAX_FILE_BYTES = 10 * 1024 * 1024

#: Deepest nesting of arrays and objects accepted (an envelope's primitive's target is 4).
MAX_DEPTH = 64

_UTF8_BOM = b"\xef\xbb\xbf"
_OTHER_BOMS = {
    b"\x00\x00\xfe\xff": "UTF-32",
    b"\xff\xfe\x00\x00": "UTF-32",
    b"\xfe\xff": "UTF-16",
    b"\xff\xfe": "UTF-16",
}
# A JSON string, or (group 1) a non-standard constant outside any string.
_CONSTANT = re.compile(r'"(?:[^"\\]|\\.)*"|(-?Infinity|NaN)')


class _NonFiniteConstant(Exception):
    pass


class _DuplicateKeyDict(dict):  # type: ignore[type-arg]
    """A decoded object that had a key twice (the duplicated keys are kept)."""

    duplicates: list[str]


def _pairs_hook(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result = dict(pairs)
    if len(result) != len(pairs):
        marked = _DuplicateKeyDict(result)
        seen: set[str] = set()
        marked.duplicates = []
        for key, _ in pairs:
            if key in seen:
                marked.duplicates.append(key)
            seen.add(key)
        return marked
    return result


def _reject_constant(name: str) -> Any:
    raise _NonFiniteConstant(name)


_DECODER = json.JSONDecoder(object_pairs_hook=_pairs_hook, parse_constant=_reject_constant)


def _line_col(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def _fail(source: str, message: str, path: str = "") -> UnreadableCommandFileError:
    return UnreadableCommandFileError(source, [Issue(path, message)])


def _scan(value: Any, source: str) -> None:
    """Reject duplicate keys and nesting deeper than MAX_DEPTH (iteratively)."""
    stack: list[tuple[Any, int, str]] = [(value, 1, "")]
    while stack:
        item, depth, path = stack.pop()
        if depth > MAX_DEPTH:
            raise _fail(source, f"nested more than {MAX_DEPTH} arrays/objects deep", path)
        if isinstance(item, dict):
            if isinstance(item, _DuplicateKeyDict):
                keys = ", ".join(repr(k) for k in item.duplicates)
                raise _fail(
                    source, f"duplicate key {keys} in one object (ambiguous: remove one)", path
                )
            for key, child in item.items():
                if isinstance(child, dict | list):
                    stack.append((child, depth + 1, f"{path}/{key}" if path else str(key)))
        else:
            for index, child in enumerate(item):
                if isinstance(child, dict | list):
                    stack.append((child, depth + 1, f"{path}/{index}" if path else str(index)))


def decode_json(data: bytes, source: str = "<data>") -> Any:
    """Decode a command file's bytes into one JSON value.

    Args:
        data: The file's content.
        source: Name used in error messages (the file name).

    Returns:
        The JSON value (dicts, lists, str, int, float, bool, None).

    Raises:
        UnreadableCommandFileError: The bytes are not one unambiguous JSON value (see
            the module's rules).
    """
    if len(data) > MAX_FILE_BYTES:
        raise _fail(
            source, f"file is {len(data)} bytes, larger than the limit of {MAX_FILE_BYTES} bytes"
        )
    if data.startswith(_UTF8_BOM):
        data = data[len(_UTF8_BOM) :]
    for bom, encoding in _OTHER_BOMS.items():
        if data.startswith(bom):
            raise _fail(source, f"not UTF-8: the file starts with a {encoding} byte-order mark")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        col = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise _fail(
            source,
            f"line {line} column {col}: not UTF-8: byte 0x{data[err.start]:02x} ({err.reason})",
        ) from None
    if not text.strip():
        raise _fail(source, "empty file: expected a JSON object or array")
    try:
        value = _DECODER.decode(text)
    except json.JSONDecodeError as err:
        if err.msg == "Extra data":
            reason = "more than one JSON value, or text after the first (one document per file)"
        else:
            reason = f"invalid JSON: {err.msg}"
        raise _fail(source, f"line {err.lineno} column {err.colno}: {reason}") from None
    except _NonFiniteConstant as err:
        where = ""
        for match in _CONSTANT.finditer(text):
            if match.group(1):
                line, col = _line_col(text, match.start(1))
                where = f"line {line} column {col}: "
                break
        raise _fail(
            source,
            f"{where}invalid JSON: {err.args[0]} is not a JSON number (numbers must be finite)",
        ) from None
    except RecursionError:
        raise _fail(source, f"nested more than {MAX_DEPTH} arrays/objects deep") from None
    except ValueError:  # an integer literal longer than Python's digit limit
        limit = sys.get_int_max_str_digits()
        long = re.search(rf"\d{{{limit + 1},}}", text)
        where = "line {} column {}: ".format(*_line_col(text, long.start())) if long else ""
        n = len(long.group()) if long else 0
        raise _fail(
            source, f"{where}invalid JSON: a number with {n} digits (at most {limit} are read)"
        ) from None
    if isinstance(value, dict | list):
        _scan(value, source)
    return value


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read a command file from disk into one JSON value.

    Args:
        path: The file.

    Returns:
        The JSON value.

    Raises:
        UnreadableCommandFileError: The file is missing, unreadable, too large, or its
            bytes are not one unambiguous JSON value.
    """
    source = os.fspath(path)
    p = Path(path)
    try:
        size = p.stat().st_size
        if p.is_dir():
            raise _fail(source, "is a directory, not a file")
        if size > MAX_FILE_BYTES:
            raise _fail(
                source, f"file is {size} bytes, larger than the limit of {MAX_FILE_BYTES} bytes"
            )
        with p.open("rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise _fail(source, "no such file") from None
    except OSError as err:
        raise _fail(source, f"cannot read the file: {err.strerror or err}") from None
    return decode_json(data, source)
