"""Every malformed or hostile command file: the right exit code and message, no motion.

The corpus is ``tests/data/malformed`` (the table in ``tests/robustness_corpus.py``),
plus files made here that are too big to commit (100 MB, a million brackets, more
primitives than the count limit). Each goes through ``harvest-bt validate`` and
``harvest-bt execute`` in-process (``main([...])``) with the executor spied on: a
file with any error never reaches ``Executor.submit`` or ``Executor.step`` and the
robot's ``qpos`` is untouched. A few run as subprocesses to show no traceback.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.cli.main import main  # noqa: E402
from primitives.executor import executor as executor_module  # noqa: E402
from primitives.loader import MAX_DEPTH, MAX_FILE_BYTES  # noqa: E402
from primitives.models import MAX_PRIMITIVES  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from robustness_corpus import CORPUS, CORPUS_DIR  # noqa: E402

NAMES = sorted(CORPUS)


def test_corpus_is_large_and_committed_as_the_table_says():
    files = sorted(p.name for p in CORPUS_DIR.iterdir())
    assert len(files) >= 60
    assert files == NAMES, "run `python tests/robustness_corpus.py` and commit the files"
    for name in NAMES:
        assert (CORPUS_DIR / name).read_bytes() == CORPUS[name][0], name


def _expect_line(lines: list[str], file: str, path: str, reason: str) -> None:
    prefix = f"{file}: {path}: " if path else f"{file}: "
    hits = [ln for ln in lines if ln.startswith(prefix) and reason in ln[len(prefix) :]]
    assert hits, f"no line starts {prefix!r} with {reason!r}: {lines}"


@pytest.mark.parametrize("name", NAMES)
def test_validate(capsys, name):
    content, code, _, path, reason = CORPUS[name]
    file = str(CORPUS_DIR / name)
    rc = main(["validate", file])
    out, err = capsys.readouterr()
    assert err == ""
    assert "Traceback" not in out
    assert rc == code, out
    if code:
        _expect_line(out.splitlines(), file, path, reason)


class SpyExecutor:
    """Records every Executor built, submit and step (real executor underneath)."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.built: list[tuple[object, np.ndarray]] = []
        self.submitted: list[object] = []
        self.steps = 0
        cls = executor_module.Executor
        init, submit, step = cls.__init__, cls.submit, cls.step
        spy = self

        def spy_init(ex, model, data, *args, **kwargs):
            init(ex, model, data, *args, **kwargs)
            spy.built.append((ex, data.qpos.copy()))

        def spy_submit(ex, primitive):
            spy.submitted.append(primitive)
            return submit(ex, primitive)

        def spy_step(ex):
            spy.steps += 1
            return step(ex)

        monkeypatch.setattr(cls, "__init__", spy_init)
        monkeypatch.setattr(cls, "submit", spy_submit)
        monkeypatch.setattr(cls, "step", spy_step)

    def assert_no_motion(self) -> None:
        assert self.submitted == []
        assert self.steps == 0
        for ex, qpos0 in self.built:
            np.testing.assert_array_equal(ex.data.qpos, qpos0)


@pytest.fixture
def spy(monkeypatch):
    return SpyExecutor(monkeypatch)


@pytest.mark.parametrize("name", NAMES)
def test_execute_moves_nothing(capsys, spy, tmp_path, name):
    content, _, code, path, reason = CORPUS[name]
    file = str(CORPUS_DIR / name)
    report, rrd = tmp_path / "report.json", tmp_path / "run.rrd"
    rc = main(["execute", file, "--report", str(report), "--rrd", str(rrd)])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    assert rc == code, err
    _expect_line(err.splitlines(), file, path, reason)
    spy.assert_no_motion()
    assert not report.exists() and not rrd.exists()


def _big(tmp_path: Path) -> Path:
    """A 100 MB command file (a valid start, then spaces), made here, never committed."""
    path = tmp_path / "huge.json"
    with path.open("wb") as f:
        f.write(b'{"arm": "right", "action": "home"')
        f.truncate(100 * 1024 * 1024)
    return path


def _deep(tmp_path: Path) -> Path:
    path = tmp_path / "deep.json"
    path.write_bytes(b"[" * 1_000_000 + b"]" * 1_000_000)
    return path


def _many(tmp_path: Path) -> Path:
    path = tmp_path / "many.json"
    item = b'{"arm": "right", "action": "home"}'
    path.write_bytes(b"[" + b",".join([item] * (MAX_PRIMITIVES + 1)) + b"]")
    return path


GENERATED = {
    "100MB": (_big, 2, "", f"larger than the limit of {MAX_FILE_BYTES} bytes"),
    "million-brackets": (_deep, 2, "", f"nested more than {MAX_DEPTH}"),
    "over-count-limit": (_many, 1, "", f"too long: expected at most {MAX_PRIMITIVES} items"),
}


@pytest.mark.parametrize("case", sorted(GENERATED))
def test_generated_hostile_files(capsys, spy, tmp_path, case):
    make, code, path, reason = GENERATED[case]
    file = make(tmp_path)
    for command in ("validate", "execute"):
        rc = main([command, str(file)])
        out, err = capsys.readouterr()
        assert rc == code
        _expect_line((out if command == "validate" else err).splitlines(), str(file), path, reason)
    spy.assert_no_motion()


def test_limits_are_documented_in_the_help(capsys):
    with pytest.raises(SystemExit):
        main(["validate", "--help"])
    text = capsys.readouterr().out
    assert f"nested more than {MAX_DEPTH} deep" in text.replace("\n", " ")
    assert f"{MAX_FILE_BYTES // (1024 * 1024)} MiB" in text


def _cli(*argv: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "MUJOCO_GL": "egl"}
    return subprocess.run(
        [sys.executable, "-m", "harvest_bt", *argv],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )


def test_subprocess_validate_whole_corpus_no_traceback():
    files = [str(CORPUS_DIR / n) for n in NAMES]
    proc = _cli("validate", *files)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stdout + proc.stderr
    for name, file in zip(NAMES, files, strict=True):
        code, path, reason = CORPUS[name][1], CORPUS[name][3], CORPUS[name][4]
        if code:
            _expect_line(proc.stdout.splitlines(), file, path, reason)


@pytest.mark.parametrize(
    "name", ["integer_over_digit_limit.json", "cut_with_right_arm.json", "target_inside_stem.json"]
)
def test_subprocess_execute_no_traceback(tmp_path, name):
    proc = _cli("execute", str(CORPUS_DIR / name), "--report", str(tmp_path / "r.json"))
    assert proc.returncode == CORPUS[name][2]
    assert "Traceback" not in proc.stdout + proc.stderr
    _expect_line(proc.stderr.splitlines(), str(CORPUS_DIR / name), *CORPUS[name][3:])
    assert not (tmp_path / "r.json").exists()
    assert not Path("/tmp/hbt-pwned").exists()
