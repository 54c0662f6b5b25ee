"""A sweep's results on disk and in words: runs.csv / timings.csv, rates with exact
Clopper-Pearson 95 % intervals, ``aggregate.json`` per sweep and ``sweeps.md`` over all of them.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np


def write_csv(path: Path, rows: list[dict]) -> None:
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(r.get(k, "")) for k in keys})


def _cell(v) -> str:
    if isinstance(v, float):
        return repr(v)
    return "" if v is None else str(v)


# -- statistics --------------------------------------------------------------------
def clopper_pearson(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) interval for a proportion k/n; (0, 1) without trials."""
    from scipy.stats import beta

    if n == 0:
        return (0.0, 1.0)
    tail = (1.0 - level) / 2.0
    lo = 0.0 if k == 0 else float(beta.ppf(tail, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1.0 - tail, k + 1, n - k))
    return (lo, hi)


def rate_text(k: int, n: int, ci: tuple[float, float] | list[float]) -> str:
    """A rate with its interval in percent: "≤ 1.8 %" for 0 of 200, "≥ 98.2 %" for 200 of
    200, else "12.5 % [8.1, 17.9]"; "n/a" without runs."""
    if n == 0:
        return "n/a"
    lo, hi = ci
    if k == 0:
        return f"≤ {100 * hi:.1f} %"
    if k == n:
        return f"≥ {100 * lo:.1f} %"
    return f"{100 * k / n:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"


#: outcomes whose rates get an interval (when the run summaries carry ``outcome``); ``passed`` is the success rate
RATED_OUTCOMES = ("passed", "collision", "deadlock", "timeout")


def _rate(k: int, n: int, name: str) -> dict:
    return {f"{name}_runs": k, f"{name}_rate": k / n if n else None, f"{name}_rate_ci95": list(clopper_pearson(k, n))}


def aggregate_rows(rows: list[dict], timings: list[dict] | None = None) -> dict:
    """Per filter: contact rate with its exact 95% CI, clearance quantiles, infeasible
    rate, failed runs; when the rows have an ``outcome``, the count per outcome and the
    passed (success), collision, deadlock and timeout rates with their CIs; medians of
    ``progress`` and ``time_lost`` where known; the p99 solve time from ``timings``.
    Works on rows read back from runs.csv (strings) as well as on fresh ones."""
    out: dict[str, Any] = {"filters": {}}
    for f in sorted({str(r["filter"]) for r in rows}):
        mine = [r for r in rows if str(r["filter"]) == f]
        ok = [r for r in mine if r["status"] == "ok"]
        contact = sum(int(r["contacts"]) > 0 for r in ok)
        avoidable = sum(str(r.get("contact_avoidable")) == "True" for r in ok)
        clear = np.array([float(r["min_clearance"]) for r in ok])
        infeasible = sum(int(r["infeasible_steps"]) > 0 for r in ok)
        entry = {
            "runs": len(mine),
            "completed": len(ok),
            "failed_runs": sorted(int(r["run"]) for r in mine if r["status"] != "ok"),
            **_rate(contact, len(ok), "contact"),
            **_rate(avoidable, len(ok), "avoidable_contact"),
            "min_clearance_quantiles": {q: float(np.quantile(clear, float(q[1:]) / 100)) for q in ("p0", "p1", "p5", "p50")}
            if clear.size else {},
            "infeasible_rate": infeasible / len(ok) if ok else None,
            "behaviors": {b: sum(r["behavior"] == b for r in ok) for b in sorted({r["behavior"] for r in ok})},
        }
        outcomes = [str(r["outcome"]) for r in ok if r.get("outcome")]
        if outcomes:
            entry["outcomes"] = {o: outcomes.count(o) for o in sorted(set(outcomes))}
            for o in RATED_OUTCOMES:
                entry.update(_rate(outcomes.count(o), len(ok), o))
        for name in ("progress", "time_lost"):
            vals = [float(r[name]) for r in ok if r.get(name) not in (None, "")]
            if vals:
                entry[f"{name}_p50"] = float(np.median(vals))
        if timings is not None:
            p99 = [float(t["solve_p99_us"]) for t in timings if str(t["filter"]) == f and t["solve_p99_us"] != ""]
            entry["solve_us_p99"] = float(np.percentile(p99, 99)) if p99 else None
        out["filters"][f] = entry
    return out


def write_sweeps_md(out: Path) -> Path:
    """``out/sweeps.md``: one table over every ``out/*/aggregate.json``."""
    aggs = [json.loads(p.read_text()) for p in sorted(Path(out).glob("*/aggregate.json"))]
    with_outcomes = any("outcomes" in e for a in aggs for e in a.get("filters", {}).values())
    cols = ["sweep", "filter", "runs", "failed", "contact runs", "contact rate [95% CI]", "avoidable contact rate [95% CI]"]
    if with_outcomes:
        cols += ["outcomes", "success rate (passed) [95% CI]", "collision rate [95% CI]", "deadlock rate [95% CI]",
                 "progress p50", "time lost p50 (s)"]
    cols += ["min clearance p0 / p5 / p50 (m)", "infeasible rate", "p99 solve (µs)"]
    lines = [
        "# Monte Carlo sweeps",
        "",
        "Generated by `c3bf-mj sweep`; one row per sweep and filter. Rates are over the completed runs, with exact "
        "(Clopper-Pearson) 95% intervals in percent; no event in n runs is shown as the interval's upper bound "
        "(0 of 200: ≤ 1.8 %)." + (" Success is the outcome `passed`: a run that stood still held by the filter "
                                  "(`deadlock`) or never got past (`timeout`) is not a success; progress is the distance "
                                  "made good over v_des x duration (README, \"Summary fields\")." if with_outcomes else ""),
        "",
        "| " + " | ".join(cols) + " |",
        "|" + "---|" * len(cols),
    ]
    for agg in aggs:
        for f, e in agg.get("filters", {}).items():
            q = e.get("min_clearance_quantiles") or {}
            cells = [agg["sweep"], f, e["runs"], len(e["failed_runs"]), e["contact_runs"], _rate_cell(e, "contact"),
                     _rate_cell(e, "avoidable_contact")]
            if with_outcomes:
                cells += [outcome_counts(e) or "n/a", _rate_cell(e, "passed"), _rate_cell(e, "collision"),
                          _rate_cell(e, "deadlock"), _number(e.get("progress_p50"), "{:.2f}"),
                          _number(e.get("time_lost_p50"), "{:.2f}")]
            p99 = e.get("solve_us_p99")
            cells += [" / ".join(f"{q[k]:.3f}" for k in ("p0", "p5", "p50")) if q else "n/a",
                      "n/a" if e["infeasible_rate"] is None else f"{e['infeasible_rate']:.3f}",
                      "n/a" if p99 is None else f"{p99:.0f}"]
            lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    path = Path(out) / "sweeps.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _number(v, form: str) -> str:
    return "n/a" if v is None else form.format(v)


def _rate_cell(entry: dict, name: str) -> str:
    if f"{name}_runs" not in entry:
        return "n/a"
    return rate_text(entry[f"{name}_runs"], entry["completed"], entry[f"{name}_rate_ci95"])


def outcome_counts(entry: dict) -> str:
    """"passed 190, deadlock 3, ..." (most frequent first), or "" without outcomes."""
    counts = entry.get("outcomes") or {}
    return ", ".join(f"{o} {n}" for o, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def rate_summary(entry: dict) -> str:
    """The CLI's rates for one filter: contact, and success (passed), collision and deadlock when known."""
    text = f"contact runs {entry['contact_runs']} ({_rate_cell(entry, 'contact')}, 95% CI)"
    if "outcomes" in entry:
        text += (f", outcomes {outcome_counts(entry)}; success {_rate_cell(entry, 'passed')}, "
                 f"collision {_rate_cell(entry, 'collision')}, deadlock {_rate_cell(entry, 'deadlock')}")
    return text
