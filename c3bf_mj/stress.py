"""Robustness curves: one perturbation at a time, over levels, per robot and margin policy.

A stress file (``scenarios/stress/*.yaml``)::

    name: tracker_std
    description: ...
    perturbation: perception.obstacles.position_std     # a field path into the scenario
    levels: [0.0, 0.025, 0.05, 0.1]
    fixed: {perception.obstacles.type: tracker}          # set in every run (optional)
    bases:                                               # >= 1 scene per robot, paths relative to this file
      diff_drive_4x4: [../unicycle_crossing.yaml, ...]
    runs: 100                                            # seeded runs per (robot, level, policy)
    policies: [fixed, uncertainty]                       # filter.margin_policy values
    jitter: {initial.y: {normal: [0.0, 0.05]}}           # drawn per run (sweep distributions)
    plant: mujoco                                        # optional override of the bases' plant
    seed: 0

Run j of a cell takes base ``bases[robot][j % len]``, the jitter drawn from
``default_rng([seed, robot index, j])`` and the scenario seed (every noise
stream) from the same numbers: run j is the same scene at every level and for
every policy (common random numbers), so the curves differ by the perturbation only. Where the
``uncertainty`` margin cannot grow (no tracker and no latency: ``safety_layer.margin_grows``) the
filter is the ``fixed`` one, so that run is not made twice: its row is the ``fixed`` row, marked
``same_run_as: fixed``. ``c3bf-mj stress``
writes ``results/stress/<name>.csv`` (one row per run), ``results/robustness.md``
(one table over every stress file run so far) and PNG curves with the plots extra.
"""

from __future__ import annotations

import csv
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import Field

from c3bf_mj.errors import ScenarioError
from c3bf_mj.input_files import load_yaml
from c3bf_mj.safety_layer import margin_grows
from c3bf_mj.scenario import ROBOTS, Section, parse_scenario, validate
from c3bf_mj.sweep import MAX_RUNS, Distribution, clopper_pearson, rate_text
from c3bf_mj.sweep import set_path as _set_path

FIELDS = ("robot", "level", "policy", "run", "base", "status", "contacts", "contact_avoidable", "outcome",
          "min_clearance", "infeasible_steps", "error", "same_run_as")


def set_path(data: dict, path: str, value: Any) -> None:
    """``sweep.set_path`` making missing sections (``perception:`` ...) on the way."""
    _set_path(data, path, value, prefix="", create=True)


class StressSpec(Section):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_\-]+$")]
    description: str = ""
    perturbation: str
    levels: Annotated[list[Any], Field(min_length=1)]
    fixed: dict[str, Any] = {}
    bases: dict[str, Annotated[list[str], Field(min_length=1)]]
    runs: Annotated[int, Field(gt=0, le=MAX_RUNS)] = 100
    policies: Annotated[list[str], Field(min_length=1)] = ["fixed", "uncertainty"]
    jitter: dict[str, Distribution] = {}
    plant: str | None = None
    seed: Annotated[int, Field(ge=0)] = 0


@dataclass(frozen=True)
class Job:
    robot: str
    level_index: int
    policy: str
    run: int


class Stress:
    """A validated stress file: the base mappings and the jobs."""

    def __init__(self, spec: StressSpec, bases: dict[str, list[tuple[str, dict]]], source: Path):
        self.spec, self.bases, self.source = spec, bases, source

    def scenario(self, job: Job):
        s = self.spec
        r = list(self.bases).index(job.robot)
        name, base = self.bases[job.robot][job.run % len(self.bases[job.robot])]
        data = json.loads(json.dumps(base))
        rng = np.random.default_rng([s.seed, r, job.run])  # the same scene at every level and policy
        for path, dist in s.jitter.items():
            set_path(data, path, dist.draw(rng, job.run))
        for path, value in s.fixed.items():
            set_path(data, path, value)
        set_path(data, s.perturbation, s.levels[job.level_index])
        if s.plant:
            data["plant"] = s.plant
        data.setdefault("filter", {})["margin_policy"] = job.policy
        data["seed"] = int(rng.integers(2**31))
        data["name"] = f"{s.name}_{job.robot}_{job.level_index}_{job.policy}_{job.run:04d}"
        data.pop("expect", None)  # the perturbed scene may well behave otherwise; outcomes judge it
        return name, parse_scenario(data, f"{self.source} {job}")

    def same_as_fixed(self, job: Job) -> bool:
        """An ``uncertainty`` job whose margin cannot grow: the filter, and so the run, is the ``fixed`` job's."""
        return (job.policy == "uncertainty" and "fixed" in self.spec.policies
                and not margin_grows(self.scenario(job)[1]))

    def jobs(self, runs: int | None = None) -> list[Job]:
        n = self.spec.runs if runs is None else runs
        return [Job(rb, li, p, j) for rb in self.bases for li in range(len(self.spec.levels))
                for p in self.spec.policies for j in range(n)]


def load_stress(path: str | Path) -> Stress:
    path = Path(path)
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a stress file is a mapping of fields")
    spec = validate(StressSpec, data, str(path))
    bad = [r for r in spec.bases if r not in ROBOTS]
    if bad:
        raise ScenarioError(f"{path}: bases: unknown robot {bad[0]!r}; valid: {', '.join(ROBOTS)}")
    for p in spec.policies:
        if p not in ("fixed", "uncertainty"):
            raise ScenarioError(f"{path}: policies: {p!r} is not valid; valid: 'fixed', 'uncertainty'")
    bases = {}
    for robot, files in spec.bases.items():
        bases[robot] = []
        for f in files:
            full = (path.parent / f).resolve()
            data = load_yaml(full)
            if not isinstance(data, dict) or data.get("robot") != robot:
                raise ScenarioError(f"{path}: bases.{robot}: {f} is a scene for {data.get('robot')!r}")
            bases[robot].append((Path(f).stem, data))
    stress = Stress(spec, bases, path)
    for job in stress.jobs(1):  # every path exists and every level validates
        stress.scenario(job)
    return stress


def run_job(stress: Stress, job: Job) -> dict:
    """One run's row; never raises."""
    from c3bf_mj.runner import run

    row: dict[str, Any] = {"robot": job.robot, "level": stress.spec.levels[job.level_index], "policy": job.policy,
                           "run": job.run}
    try:
        base, scn = stress.scenario(job)
        s = run(scn).summary
        row.update(base=base, status="ok" if s["complete"] else "incomplete", contacts=s["contacts"],
                   contact_avoidable=s["contact_avoidable"], outcome=s.get("outcome", ""),
                   min_clearance=s["min_clearance"], infeasible_steps=s["infeasible_steps"], error="")
    except Exception as exc:  # a failed run is a row
        row.update(base="", status="failed", error=f"{type(exc).__name__}: {exc}".replace("\n", " "))
    return row


def execute(stress: Stress, out: Path, workers: int = 2, runs: int | None = None, progress: bool = True) -> Path:
    """Run every job (on the embedded Dask pool when workers > 1); write ``out/stress/<name>.csv``."""
    from tqdm import tqdm

    from c3bf_mj.result_folder import writable_folder

    folder = writable_folder(Path(out) / "stress")  # before the runs, not after
    jobs, twins = [], []
    for job in stress.jobs(runs):
        (twins if stress.same_as_fixed(job) else jobs).append(job)
    checkpoint = Checkpoint(folder / f"{stress.spec.name}.partial.csv", stress, runs)
    made = checkpoint.rows(jobs)
    if made and progress:
        print(f"{stress.spec.name}: resuming, {len(made)} of {len(jobs)} runs already made ({checkpoint.path})")
    rows = list(made.values())
    jobs = [j for j in jobs if j not in made]
    bar = tqdm(total=len(jobs), desc=stress.spec.name, unit="run", disable=not progress)

    def keep(row: dict) -> None:
        rows.append(row)
        checkpoint.add(row)
        bar.update(1)

    with checkpoint:
        if workers <= 1:
            for j in jobs:
                keep(run_job(stress, j))
        else:
            import logging

            from distributed import Client, LocalCluster, as_completed

            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                              silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
                for fut in as_completed([client.submit(run_job, stress, j, pure=False) for j in jobs]):
                    keep(fut.result())
    bar.close()
    fixed = {(r["robot"], r["level"], r["run"]): r for r in rows if r["policy"] == "fixed"}
    for job in twins:
        twin = fixed[(job.robot, stress.spec.levels[job.level_index], job.run)]
        rows.append({**twin, "policy": job.policy, "same_run_as": "fixed"})
    rows.sort(key=lambda r: (r["robot"], str(r["level"]), r["policy"], r["run"]))
    path = folder / f"{stress.spec.name}.csv"
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as fh:
        w = _writer(fh)
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)
    checkpoint.path.unlink(missing_ok=True)
    checkpoint.stamp.unlink(missing_ok=True)
    meta = {"name": stress.spec.name, "perturbation": stress.spec.perturbation, "fixed": stress.spec.fixed,
            "levels": stress.spec.levels, "runs_per_cell": runs or stress.spec.runs,
            "plant": stress.spec.plant, "source": str(stress.source)}
    path.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")
    return path


def _writer(fh) -> csv.DictWriter:
    """The stress CSV's writer: the columns of FIELDS, a missing one left empty."""
    return csv.DictWriter(fh, fieldnames=FIELDS, restval="", extrasaction="ignore", lineterminator="\n")


def code_digest() -> str:
    """sha256 of the package's sources and the models: what a stress run's rows depend on besides the spec."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted([*root.rglob("*.py"), *(root.parent / "models").rglob("*")]):
        if f.is_file():
            h.update(f.relative_to(root.parent).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


class Checkpoint:
    """``<name>.partial.csv``: each run's row as it ends, so an interrupted stress run resumes where
    it stopped. Its rows are reused only for the same spec (levels, bases, jitter, runs) and the same
    code (``code_digest``), recorded in ``<name>.partial.json``; otherwise they are discarded.
    ``execute`` deletes both once the CSV is written."""

    def __init__(self, path: Path, stress: Stress, runs: int | None):
        self.path, self.stamp, self.levels = path, path.with_suffix(".json"), stress.spec.levels
        spec = repr(stress.spec) + json.dumps({"bases": stress.bases, "runs": runs or stress.spec.runs},
                                              sort_keys=True, default=str)
        self.key = {"spec": hashlib.sha256(spec.encode()).hexdigest(), "code": code_digest()}
        self._fh = None

    def rows(self, jobs: list[Job]) -> dict[Job, dict]:
        """The rows already made for these jobs (levels and runs typed as the jobs'), by job; none if
        stale. A failed run, or a line it cannot read, is made again."""
        if not self.path.exists():
            return {}
        try:
            stale = json.loads(self.stamp.read_text()) != self.key
            with self.path.open() as fh:
                stale = stale or fh.readline().rstrip("\n") != ",".join(FIELDS)
        except (OSError, ValueError):
            stale = True
        if stale:
            print(f"{self.path.name}: made by another spec or code (or unreadable), discarded")
            self.path.unlink()
            return {}
        wanted = set(jobs)
        index = {str(v): i for i, v in enumerate(self.levels)}
        out = {}
        for r in read_rows(self.path):
            if r.get(FIELDS[-1]) is None or r["status"] == "failed" or not r["run"].isdigit():
                continue  # cut short by a kill, or made again
            job = Job(r["robot"], index.get(r["level"], -1), r["policy"], int(r["run"]))
            if job in wanted:
                out[job] = {**r, "level": self.levels[job.level_index], "run": job.run}
        return out

    def __enter__(self):
        new = not self.path.exists()
        if not new:  # a line cut short by a kill ends the file: cut it off before appending
            text = self.path.read_bytes()
            if text and not text.endswith(b"\n"):
                self.path.write_bytes(text[: text.rfind(b"\n") + 1])
        self.stamp.write_text(json.dumps(self.key) + "\n")
        self._fh = self.path.open("a", newline="")
        self._writer = _writer(self._fh)
        if new:
            self._writer.writeheader()
        return self

    def add(self, row: dict) -> None:
        self._writer.writerow(row)
        self._fh.flush()

    def __exit__(self, *exc) -> None:
        self._fh.close()


def cells(rows: list[dict]) -> list[dict]:
    """Per (robot, level, policy): runs, contact rate with its exact 95 % interval, avoidable and
    deadlock rates, min clearance p5 (m)."""
    out = []
    keys = sorted({(r["robot"], r["level"], r["policy"]) for r in rows}, key=lambda k: (k[0], float(k[1]), k[2]))
    for robot, level, policy in keys:
        mine = [r for r in rows if (r["robot"], r["level"], r["policy"]) == (robot, level, policy)]
        ok = [r for r in mine if r["status"] == "ok"]
        n = len(ok)
        contact = sum(int(r["contacts"]) > 0 for r in ok)
        avoid = sum(str(r["contact_avoidable"]) == "True" for r in ok)
        dead = sum(r.get("outcome") == "deadlock" for r in ok)
        clear = np.array([float(r["min_clearance"]) for r in ok if r["min_clearance"] not in ("", None)])
        out.append({
            "robot": robot, "level": float(level), "policy": policy, "runs": len(mine), "completed": n,
            "contact": contact, "contact_ci": clopper_pearson(contact, n), "avoidable": avoid, "deadlock": dead,
            "deadlock_known": any(r.get("outcome") for r in ok),
            "clearance_p5": float(np.percentile(clear, 5)) if clear.size else None,
        })
    return out


def read_rows(path: Path) -> list[dict]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def write_robustness_md(out: Path) -> Path:
    """``out/robustness.md`` over every ``out/stress/*.csv``, and PNG curves when matplotlib is there."""
    lines = ["# Robustness curves", "",
             "Written by `c3bf-mj stress` (specs: `scenarios/stress/`). One perturbation at a time; each cell is",
             "seeded runs over the robot's base scenes with the same draws for both margin policies. Rates with",
             "exact (Clopper-Pearson) 95 % intervals; avoidable: contacts the oracle says braking or turning",
             "could still have avoided; clearance p5: the 5th percentile of the runs' minimum clearance.", ""]
    finished = [p for p in sorted((Path(out) / "stress").glob("*.csv")) if not p.name.endswith(".partial.csv")]
    for csv_path in finished:
        meta = json.loads(csv_path.with_suffix(".json").read_text())
        rows = read_rows(csv_path)
        lines += [f"## {meta['name']}: `{meta['perturbation']}`", "",
                  f"Fixed: `{json.dumps(meta['fixed'])}`; {meta['runs_per_cell']} runs per cell; plant "
                  f"{meta['plant'] or 'as in the base scenes'}; spec `{Path(meta['source']).name}`.", ""]
        shared: dict[str, set[float]] = {}
        for r in rows:
            if r.get("same_run_as"):
                shared.setdefault(r["robot"], set()).add(float(r["level"]))
        if shared:
            where = "; ".join(f"{robot} at {', '.join(f'{v:g}' for v in sorted(levels))}"
                              for robot, levels in sorted(shared.items()))
            lines += [f"`uncertainty` rows that are the `fixed` runs (no tracker and no latency, so that margin "
                      f"is zero): {where}.", ""]
        lines += ["| robot | level | policy | runs | contact rate [95% CI] | avoidable | deadlock | clearance p5 (m) |",
                  "|---|---|---|---|---|---|---|---|"]
        for c in cells(rows):
            dead = str(c["deadlock"]) if c["deadlock_known"] else "n/a"
            p5 = "-" if c["clearance_p5"] is None else f"{c['clearance_p5']:+.3f}"
            lines.append(f"| {c['robot']} | {c['level']:g} | {c['policy']} | {c['runs']} "
                         f"| {rate_text(c['contact'], c['completed'], c['contact_ci'])} | {c['avoidable']} | {dead} | {p5} |")
        lines.append("")
        png = _curve(csv_path, meta, rows)
        if png:
            lines += [f"![{meta['name']}]({png.relative_to(out).as_posix()})", ""]
    path = Path(out) / "robustness.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _curve(csv_path: Path, meta: dict, rows: list[dict]) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    cs = cells(rows)
    robots = sorted({c["robot"] for c in cs})
    fig, axes = plt.subplots(1, len(robots), figsize=(4.2 * len(robots), 3.2), squeeze=False)
    for ax, robot in zip(axes[0], robots):
        for policy, style in (("fixed", "-o"), ("uncertainty", "--s")):
            mine = [c for c in cs if c["robot"] == robot and c["policy"] == policy]
            if not mine:
                continue
            x = [c["level"] for c in mine]
            y = [c["contact"] / c["completed"] if c["completed"] else np.nan for c in mine]
            lo = [c["contact_ci"][0] for c in mine]
            hi = [c["contact_ci"][1] for c in mine]
            ax.plot(x, y, style, label=policy)
            ax.fill_between(x, lo, hi, alpha=0.2)
        ax.set_title(robot)
        ax.set_xlabel(meta["perturbation"].split(".")[-1])
        ax.set_ylabel("contact rate")
        ax.set_ylim(-0.02, 1.02)
        ax.legend()
    fig.tight_layout()
    png = csv_path.with_suffix(".png")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
