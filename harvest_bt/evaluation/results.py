"""The run directory: ``results.jsonl`` (one report per line), ``run.json``, a lock.

Each finished report is appended as one line and made durable (flush + fsync) before
the next, so a run killed at any moment leaves every finished episode on disk and at
most one partial last line. :meth:`RunDir.load` keeps the complete lines, cuts a
partial last line off the file, and lets a resumed run skip the keys it holds.
"""

from __future__ import annotations

import fcntl
import json
import os
import warnings
from pathlib import Path
from typing import IO, Any

from harvest_bt.evaluation.errors import EvaluationError

#: Version of the run directory's layout (``run.json``'s ``format``).
RUN_FORMAT = 1


class RunDir:
    """An evaluation's output directory, locked while a run writes to it.

    Args:
        path: The directory (created if missing).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            raise EvaluationError(f"--out {self.path}: exists and is not a directory")
        self.path.mkdir(parents=True, exist_ok=True)
        self.results_path = self.path / "results.jsonl"
        self.errors_path = self.path / "errors.jsonl"
        self.run_path = self.path / "run.json"
        self._lock: IO[str] | None = None

    def __enter__(self) -> RunDir:
        """Take the directory's lock (one writer at a time)."""
        lock = open(self.path / ".eval.lock", "w")  # noqa: SIM115 - held until __exit__
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            lock.close()
            raise EvaluationError(
                f"--out {self.path}: another harvest-bt eval is writing there (locked)"
            ) from exc
        self._lock = lock
        return self

    def __exit__(self, *exc: object) -> None:
        """Release the lock."""
        if self._lock is not None:
            fcntl.flock(self._lock, fcntl.LOCK_UN)
            self._lock.close()
            self._lock = None

    def check_settings(self, settings: dict[str, Any]) -> None:
        """Write ``run.json`` on a fresh directory; on a resumed one, insist it matches.

        Raises:
            EvaluationError: The directory holds a run with other settings (the
                message lists each differing option).
        """
        if not self.run_path.exists():
            _write_durable(
                self.run_path,
                json.dumps({"format": RUN_FORMAT, "settings": settings}, indent=2) + "\n",
            )
            return
        try:
            held = json.loads(self.run_path.read_text(encoding="utf-8"))["settings"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise EvaluationError(f"{self.run_path}: unreadable run settings: {exc}") from exc
        diff = [
            f"{k}: DIR has {held.get(k)!r}, this run asks {settings.get(k)!r}"
            for k in sorted(set(held) | set(settings))
            if held.get(k) != settings.get(k)
        ]
        if diff:
            raise EvaluationError(
                f"--out {self.path} holds a run with other settings ({'; '.join(diff)}); "
                "resume with the same options or choose another --out"
            )

    def load(self) -> dict[str, dict[str, Any]]:
        """The reports already in ``results.jsonl``, by key (first of any duplicate).

        A partial last line (a run killed while writing) is cut off the file.

        Raises:
            EvaluationError: A line other than the last is not a JSON report with a key
                (names the file and line).
        """
        if not self.results_path.exists():
            return {}
        raw = self.results_path.read_bytes()
        lines = raw.split(b"\n")
        # Everything up to the last newline is complete; the rest is a partial line.
        complete, tail = lines[:-1], lines[-1]
        records: dict[str, dict[str, Any]] = {}
        duplicates = 0
        good_bytes = 0
        for number, line in enumerate(complete, start=1):
            good_bytes += len(line) + 1
            if not line.strip():
                continue
            try:
                record = json.loads(line)
                key = record["key"]
            except (ValueError, KeyError, TypeError) as exc:
                if number == len(complete) and not tail:
                    # The last line is complete but garbled: the same as truncated.
                    good_bytes -= len(line) + 1
                    warnings.warn(
                        f"{self.results_path}:{number}: unreadable last line dropped ({exc})",
                        stacklevel=2,
                    )
                    break
                raise EvaluationError(
                    f"{self.results_path}:{number}: not a JSON report with a 'key' ({exc}); "
                    "fix or remove that line"
                ) from exc
            if key in records:
                duplicates += 1
                continue
            records[key] = record
        if tail or good_bytes != len(raw):
            with open(self.results_path, "r+b") as f:
                f.truncate(good_bytes)
                f.flush()
                os.fsync(f.fileno())
        if duplicates:
            warnings.warn(
                f"{self.results_path}: {duplicates} duplicate key(s), the first kept",
                stacklevel=2,
            )
        return records

    def append(self, record: dict[str, Any]) -> None:
        """Append one report as one line, durably (flush + fsync)."""
        _append_line(self.results_path, record)

    def append_error(self, record: dict[str, Any]) -> None:
        """Append one failed episode to ``errors.jsonl`` (retried on resume)."""
        _append_line(self.errors_path, record)


def _append_line(path: Path, record: dict[str, Any]) -> None:
    line = json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n"
    with open(path, "a", encoding="utf-8") as f:
        f.write(line)
        f.flush()
        os.fsync(f.fileno())


def _write_durable(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
