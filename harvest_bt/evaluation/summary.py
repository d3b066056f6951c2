"""Figures of a run: ``summary.json``, ``summary.md`` (a table like CoPickVLM's Table 1).

One row per truss difficulty and method, from the reports in ``results.jsonl``:

- success rate: harvested trusses / ripe trusses, with a 95 % Wilson interval;
- occlusion F1 (and accuracy): each truss's *first* occlusion answer (before any leaf
  moved; the perceiver's truss paired with the true one by the report's
  ``perceived_id``, or, in a one-truss scene asked about one truss, that one) against
  the ground truth, occluded when the measured occluded share of its
  cut-point region is at least :data:`OCCLUDED_RATIO`; F1 is undefined (``null``,
  ``n/a`` in the table) when neither truth nor answers hold an occluded cut point;
- cut point error [mm]: distance from the cut point sent to the cutter to the true one;
- decision latency [ms]: the perceiver's latency, every question of the episode;
- cycle time [s]: simulated time from choosing a truss to its outcome, harvested only;
- collisions per truss: arm-arm + arm-plant + arm-fruit contact onsets / trusses;
- leaf attempts: per truss;
- harvested with no fruit crushed: harvested trusses whose report says no fruit was
  kept pressed by the robot over the crush force (``fruit_crushed`` false; the issue's
  definition of a harvest, which the ``harvested`` outcome itself requires since
  2026-12-25: the two agree on reports written since; reports without the key count
  as not known: ``null``), and the median of the trusses' largest sustained fruit
  force [N].
"""

from __future__ import annotations

import json
import math
import statistics
from collections import Counter
from pathlib import Path
from typing import Any

from harvest_bt.evaluation.methods import METHODS

#: Ground truth calls a cut point occluded from this occluded share on (the oracle's
#: threshold; the scene classes are easy 0, moderate 0.1-0.7, hard > 0.9).
OCCLUDED_RATIO = 0.05

#: z of the two-sided 95 % interval.
Z95 = 1.959963984540054

_DIFFICULTY_ORDER = {"easy": 0, "moderate": 1, "hard": 2}


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (``(0, 1)`` when ``n`` is 0)."""
    if n <= 0:
        return (0.0, 1.0)
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in 0..n={n}, got {successes}")
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def _mean(values: list[float]) -> float | None:
    return round(statistics.fmean(values), 3) if values else None


def _median(values: list[float]) -> float | None:
    return round(statistics.median(values), 3) if values else None


def _first_occlusion_answers(record: dict[str, Any]) -> dict[str, bool]:
    """Perceived truss id -> its first occlusion answer's ``occluded``."""
    first: dict[str, bool] = {}
    for d in record.get("decisions", []):
        if d.get("question") != "occlusion":
            continue
        answer = d.get("answer") or {}
        if "occluded" not in answer or d.get("truss") in first:
            continue
        first[d.get("truss", "")] = bool(answer["occluded"])
    return first


class _Group:
    """Accumulates one (difficulty, method) row."""

    def __init__(self) -> None:
        self.episodes: set[str] = set()
        self.unfinished: set[str] = set()
        self.trusses = 0
        self.harvested = 0
        self.uncrushed = 0
        self.crush_known = True
        self.fruit_force: list[float] = []
        self.outcomes: Counter[str] = Counter()
        self.reasons: Counter[str] = Counter()
        self.tp = self.fp = self.fn = self.tn = 0
        self.cut_err: list[float] = []
        self.latency: list[float] = []
        self.cycle: list[float] = []
        self.leaf: list[float] = []
        self.collisions = 0
        self.sim_time: list[float] = []
        self.wall_time: list[float] = []

    def row(self) -> dict[str, Any]:
        lo, hi = wilson_interval(self.harvested, self.trusses)
        judged = self.tp + self.fp + self.fn + self.tn
        f1_den = 2 * self.tp + self.fp + self.fn
        return {
            "episodes": len(self.episodes),
            "episodes_at_time_limit": len(self.unfinished),
            "trusses": self.trusses,
            "harvested": self.harvested,
            "success_rate": round(self.harvested / self.trusses, 4) if self.trusses else None,
            "success_ci95": [round(lo, 4), round(hi, 4)],
            "harvested_uncrushed": self.uncrushed if self.crush_known else None,
            "success_rate_uncrushed": round(self.uncrushed / self.trusses, 4)
            if self.trusses and self.crush_known
            else None,
            "success_uncrushed_ci95": [
                round(c, 4) for c in wilson_interval(self.uncrushed, self.trusses)
            ]
            if self.crush_known
            else None,
            "fruit_force_n_median": _median(self.fruit_force),
            "occlusion_judged": judged,
            "occlusion_f1": round(2 * self.tp / f1_den, 4) if f1_den else None,
            "occlusion_accuracy": round((self.tp + self.tn) / judged, 4) if judged else None,
            "occlusion_confusion": {"tp": self.tp, "fp": self.fp, "fn": self.fn, "tn": self.tn},
            "cut_error_mm_mean": _mean(self.cut_err),
            "cut_error_mm_median": _median(self.cut_err),
            "cut_points": len(self.cut_err),
            "decision_latency_ms_mean": _mean(self.latency),
            "decision_latency_ms_median": _median(self.latency),
            "cycle_time_s_mean": _mean(self.cycle),
            "collisions_per_truss": round(self.collisions / self.trusses, 4)
            if self.trusses
            else None,
            "leaf_attempts_mean": _mean(self.leaf),
            "sim_time_s_mean": _mean(self.sim_time),
            "wall_time_s_mean": _mean(self.wall_time),
            "outcomes": dict(sorted(self.outcomes.items())),
            "reasons": dict(self.reasons.most_common()),
        }


def summarise(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Table rows (one per truss difficulty and method) from episode reports."""
    groups: dict[tuple[str, str], _Group] = {}
    meta: dict[str, dict[str, Any]] = {}
    for rec in records:
        method = rec.get("method") or rec.get("tree", "?")
        meta.setdefault(
            method,
            {
                "tree": rec.get("tree"),
                "perceiver": rec.get("perceiver"),
                "upper_bound": bool(rec.get("upper_bound", False)),
            },
        )
        first = _first_occlusion_answers(rec)
        decisions = rec.get("decisions", [])
        totals = rec.get("totals", {})
        coll = totals.get("collisions", {})
        n_coll = sum(int(coll.get(k, 0)) for k in ("arm_arm", "arm_plant", "arm_fruit"))
        trusses = rec.get("trusses", [])
        touched: set[tuple[str, str]] = set()
        for t in trusses:
            g = groups.setdefault((t["difficulty"], method), _Group())
            touched.add((t["difficulty"], method))
            g.episodes.add(rec.get("key", str(id(rec))))
            if rec.get("finished") is False:
                g.unfinished.add(rec.get("key", str(id(rec))))
            g.trusses += 1
            g.harvested += t["outcome"] == "harvested"
            if "fruit_crushed" in t:
                g.uncrushed += t["outcome"] == "harvested" and not t["fruit_crushed"]
                g.fruit_force.append(float(t["fruit_force_n"]))
            else:
                g.crush_known = False
            g.outcomes[t["outcome"]] += 1
            if t.get("reason"):
                g.reasons[t["reason"]] += 1
            if t.get("cut_error_mm") is not None:
                g.cut_err.append(float(t["cut_error_mm"]))
            if t["outcome"] == "harvested" and t.get("cycle_time_s") is not None:
                g.cycle.append(float(t["cycle_time_s"]))
            g.leaf.append(float(t.get("leaf_attempts", 0)))
            pid = t.get("perceived_id")
            if pid is None and len(trusses) == 1 and len(first) == 1:
                # The tree never reached an outcome for it (time limit): with one truss
                # in the scene and one asked about, they are the same truss.
                pid = next(iter(first))
            if pid is not None and pid in first:
                truth = float(t["occlusion_ratio"]) >= OCCLUDED_RATIO
                said = first[pid]
                g.tp += truth and said
                g.fp += (not truth) and said
                g.fn += truth and not said
                g.tn += (not truth) and not said
        # Episode-level figures go to every row the episode's trusses fall in, shared
        # out by truss so that a mixed episode is not counted three times.
        share = {k: sum(t["difficulty"] == k[0] for t in trusses) / len(trusses) for k in touched}
        for k in touched:
            g = groups[k]
            g.collisions += n_coll * share[k]
            g.latency.extend(float(d.get("latency_ms", 0.0)) for d in decisions)
            g.sim_time.append(float(totals.get("sim_time_s", 0.0)))
            g.wall_time.append(float(totals.get("wall_time_s", 0.0)))
    order = list(METHODS)
    rows = []
    for (difficulty, method), g in sorted(
        groups.items(),
        key=lambda kv: (
            _DIFFICULTY_ORDER.get(kv[0][0], 9),
            order.index(kv[0][1]) if kv[0][1] in order else 99,
            kv[0][1],
        ),
    ):
        rows.append({"difficulty": difficulty, "method": method, **meta[method], **g.row()})
    return rows


def _fmt(value: Any, spec: str = ".1f") -> str:
    return "n/a" if value is None else format(value, spec)


def _rate(rate: float | None, ci: list[float] | None) -> str:
    if rate is None or ci is None:
        return "n/a"
    return f"{100 * rate:.0f} % ({100 * ci[0]:.0f}-{100 * ci[1]:.0f})"


def _code_text(code: dict[str, Any] | None) -> str:
    if not code or "commit" not in code:
        return "."
    return f"; code {code['commit'][:10]}{' (+ uncommitted changes)' if code['dirty'] else ''}."


def markdown(summary: dict[str, Any]) -> str:
    """The summary table (Markdown), with the run's command line and settings."""
    lines = [
        "| difficulty | method | n | success (95 % CI) | occl. F1 | occl. acc. "
        "| cut err. [mm] | latency [ms] | cycle [s] | collisions / truss | leaf attempts "
        "| no fruit crushed (95 % CI) | fruit force [N] |",
        "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in summary["rows"]:
        label = r["method"] + (" (upper bound)" if r.get("upper_bound") else "")
        success = _rate(r["success_rate"], r["success_ci95"])
        lines.append(
            f"| {r['difficulty']} | {label} | {r['trusses']} | {success} "
            f"| {_fmt(r['occlusion_f1'], '.2f')} | {_fmt(r['occlusion_accuracy'], '.2f')} "
            f"| {_fmt(r['cut_error_mm_mean'])} | {_fmt(r['decision_latency_ms_mean'])} "
            f"| {_fmt(r['cycle_time_s_mean'])} | {_fmt(r['collisions_per_truss'], '.2f')} "
            f"| {_fmt(r['leaf_attempts_mean'], '.2f')} "
            f"| {_rate(r.get('success_rate_uncrushed'), r.get('success_uncrushed_ci95'))} "
            f"| {_fmt(r.get('fruit_force_n_median'), '.0f')} |"
        )
    lines += [
        "",
        "| difficulty | method | outcomes | most common reasons | at time limit |",
        "|---|---|---|---|---:|",
    ]
    for r in summary["rows"]:
        outcomes = ", ".join(f"{k} {v}" for k, v in r["outcomes"].items())
        reasons = ", ".join(f"{k} {v}" for k, v in list(r["reasons"].items())[:3]) or "-"
        lines.append(
            f"| {r['difficulty']} | {r['method']} | {outcomes} | {reasons} "
            f"| {r.get('episodes_at_time_limit', 0)} |"
        )
    s = summary["settings"]
    head = [
        "# harvest-bt evaluation",
        "",
        *([f"`{summary['command']}`", ""] if summary.get("command") else []),
        f"{summary['episodes_done']} of {summary['episodes_planned']} planned episodes "
        f"({summary['errors']} errors); perceiver {s['perceiver']}, approach "
        f"{s['approach']}, sim-time limit {s['max_sim_time_s']} s, "
        f"{s['max_leaf_attempts']} leaf attempts, noise {'on' if s['noise'] else 'off'}"
        + _code_text(summary.get("code")),
        "n = ripe trusses. Cut error: mean over trusses with a cut point sent. "
        "Latency: perceiver answer, mean. Cycle: harvested trusses, simulated time. "
        "Occl. F1: first occlusion answer per truss vs ground truth (n/a: no occluded "
        "cut point in truth or answers). No fruit crushed: harvested with no fruit kept "
        "pressed by the robot over the crush force (the issue's harvest); fruit force: "
        "median of each truss's largest sustained robot force on its fruit.",
        "",
    ]
    return "\n".join([*head, *lines]) + "\n"


def code_version() -> dict[str, Any]:
    """The harvest-bt version and, in a git checkout, the commit and whether it is dirty."""
    import subprocess

    from primitives._version import __version__

    here = Path(__file__).resolve().parent
    info: dict[str, Any] = {"version": __version__}
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5
        )
        status = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return info
    if commit.returncode == 0:
        info["commit"] = commit.stdout.strip()
        info["dirty"] = bool(status.stdout.strip())
    return info


def build_summary(
    records: list[dict[str, Any]],
    settings: dict[str, Any],
    planned: int,
    errors: int = 0,
    command: str | None = None,
    extra: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The ``summary.json`` object."""
    return {
        "command": command,
        "settings": settings,
        "episodes_planned": planned,
        "episodes_done": len(records),
        "errors": errors,
        "occluded_ratio_threshold": OCCLUDED_RATIO,
        "code": code_version(),
        **(extra or {}),
        "rows": summarise(records),
    }


def write_summary(out_dir: str | Path, summary: dict[str, Any]) -> list[Path]:
    """Write ``summary.json``, ``summary.md`` and ``summary.png``; returns their paths."""
    from harvest_bt.evaluation.plot import draw_success

    out = Path(out_dir)
    paths = [out / "summary.json", out / "summary.md", out / "summary.png"]
    paths[0].write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    paths[1].write_text(markdown(summary), encoding="utf-8")
    draw_success(summary["rows"], paths[2])
    return paths
