"""Monte Carlo sweeps: a base scenario, distributions over its fields, many runs.

A sweep file (``scenarios/sweeps/*.yaml``)::

    name: unicycle_overtaking_mc
    base: ../unicycle_overtaking.yaml          # relative to the sweep file
    runs: 200
    seed: 0
    filters: [c3bf, none]                      # every run once per filter
    vary:
      obstacles[0].motion.velocity[0]: {uniform: [0.1, 0.6]}
      initial.y: {normal: [0.0, 0.1]}
      obstacles[0].shape.radius: {choice: [0.2, 0.3]}
      filter.gamma: {grid: [0.5, 1.0]}         # cycles through the values, run by run
    traffic: {pattern: mixed, count: 20}       # optional: generated obstacles (c3bf_mj/traffic.py)

A filter is a type or a named variant, ``{name: c3bf_pure, filter: {type: c3bf,
backup: none}}`` (those fields set in the run's ``filter`` section); its label
(the type or the name) is the ``filter`` column of runs.csv.

Run i draws from ``numpy.random.default_rng([seed, i])`` in the order the fields
are written, so a run's scenario depends only on (spec, seed, i), never on
which worker ran it or in what order: ``runs.csv`` is identical on 1 worker, on
a local pool and on a Dask cluster. ``grid`` fields take mixed-radix turns
(run i -> cell i mod prod(len)). Unless ``seed`` is itself varied, run i's
scenario ``seed`` (its estimate noise) is :func:`run_seed` (the i-th child of the
sweep seed's ``numpy.random.SeedSequence``), so runs do not share one noise
sequence; it is a column of ``runs.csv``. Every run's scenario is drawn and
validated before the first run starts: an invalid draw is one error naming the
run and the field, and nothing is written. Timings, which are not
deterministic, go to ``timings.csv``.

Rates (contact; with the runs' ``outcome``: success = passed, collision,
deadlock, timeout) come with exact Clopper-Pearson 95 % intervals; 0 of n is
written as its upper bound (0 of 200: "<= 1.8 %"). A run that stood still
(deadlock) or never got past (timeout) is not a success: safety bought by never
moving counts against a filter.

Execution: ``workers=1`` runs in this process; ``workers>1`` starts an embedded
Dask ``LocalCluster`` of processes (nothing to start by hand); ``scheduler``
sends the runs to an existing Dask cluster. A run that raises is a ``failed``
row with the error; a worker that dies has its runs retried elsewhere by Dask,
and a run that keeps killing workers is reported as failed: no other run's
result is lost.
"""

from __future__ import annotations

import json
import re
import sys
import time
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import Discriminator, Field, Tag, model_validator

from c3bf_mj.errors import C3BFError, ScenarioError
from c3bf_mj.result_folder import writable_folder
from c3bf_mj.scenario import Finite, Section
from c3bf_mj.sweep_report import (  # noqa: F401  (re-exported)
    RATED_OUTCOMES, aggregate_rows, clopper_pearson, outcome_counts, rate_summary, rate_text, write_csv, write_sweeps_md,
)
from c3bf_mj.traffic import TRAFFIC_STREAM, TrafficSpec, generate

#: the most runs one sweep may ask for (each run's scenario is drawn and validated before the first starts)
MAX_RUNS = 10_000
#: summary fields copied into runs.csv (then the scene's expected behaviour)
SUMMARY_FIELDS = ("outcome", "contacts", "contact_avoidable", "min_clearance", "min_h", "margin_breaches",
                  "cone_breaches", "infeasible_steps", "behavior", "progress", "time_lost")
CSV_FIELDS = SUMMARY_FIELDS + ("expected",)


class Uniform(Section):
    uniform: Annotated[list[Finite], Field(min_length=2, max_length=2)]

    @model_validator(mode="after")
    def _ordered(self):
        if self.uniform[0] > self.uniform[1]:
            raise ValueError("uniform: [low, high] needs low <= high")
        return self

    def draw(self, rng, i):
        return float(rng.uniform(*self.uniform))


class Normal(Section):
    normal: Annotated[list[Finite], Field(min_length=2, max_length=2)]

    @model_validator(mode="after")
    def _sigma(self):
        if self.normal[1] < 0:
            raise ValueError("normal: [mean, std] needs std >= 0")
        return self

    def draw(self, rng, i):
        return float(rng.normal(*self.normal))


class Choice(Section):
    choice: Annotated[list[Any], Field(min_length=1)]

    def draw(self, rng, i):
        return self.choice[int(rng.integers(len(self.choice)))]


class Grid(Section):
    grid: Annotated[list[Any], Field(min_length=1)]


def _kind(v: Any) -> str | None:
    return next(iter(v)) if isinstance(v, dict) and len(v) == 1 else None


Distribution = Annotated[
    Union[
        Annotated[Uniform, Tag("uniform")],
        Annotated[Normal, Tag("normal")],
        Annotated[Choice, Tag("choice")],
        Annotated[Grid, Tag("grid")],
    ],
    Discriminator(
        _kind,
        custom_error_type="distribution",
        custom_error_message="a distribution is one of {uniform: [low, high]}, {normal: [mean, std]}, "
        "{choice: [values]}, {grid: [values]}",
    ),
]


FilterType = Literal["c3bf", "dpcbf", "ellipse", "hocbf", "none"]


class FilterVariant(Section):
    """A filter under a name of its own: ``{name: c3bf_pure, filter: {type: c3bf, backup: none}}`` sets
    these fields of the scenario's ``filter`` section (checked when the runs' scenarios are validated)."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_\-]+$")]
    filter: dict[str, Any]


class SweepSpec(Section):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_\-]+$")]
    description: str = ""
    base: str
    runs: Annotated[int, Field(gt=0, le=MAX_RUNS)]
    seed: Annotated[int, Field(ge=0)] = 0
    #: a filter type, or a named variant; the label (type or name) is the ``filter`` column of runs.csv
    filters: Annotated[list[Union[FilterType, FilterVariant]], Field(min_length=1)] = ["c3bf"]
    vary: dict[str, Distribution] = {}
    #: generated obstacles replacing the base scene's (c3bf_mj/traffic.py)
    traffic: TrafficSpec | None = None
    keep_recordings: bool = True

    @model_validator(mode="after")
    def _unique_labels(self):
        labels = filter_labels(self)
        for j, label in enumerate(labels):
            if label in labels[:j]:
                raise ValueError(f"filters[{j}]: the label {label!r} is used twice")
        return self

    @property
    def labels(self) -> list[str]:
        return filter_labels(self)


def filter_labels(spec: SweepSpec) -> list[str]:
    return [f if isinstance(f, str) else f.name for f in spec.filters]


def filter_fields(spec: SweepSpec, label: str) -> dict[str, Any]:
    """The scenario ``filter`` fields the filter ``label`` sets."""
    for f in spec.filters:
        if f == label:
            return {"type": f}
        if isinstance(f, FilterVariant) and f.name == label:
            return dict(f.filter)
    raise KeyError(label)


# -- paths into the scenario -------------------------------------------------------
_PATH = re.compile(r"[A-Za-z_]\w*(?:\[\d+\]|\.[A-Za-z_]\w*)*")
_TOKEN = re.compile(r"[A-Za-z_]\w*|\[(\d+)\]")


def parse_path(path: str) -> list[str | int]:
    """``obstacles[0].motion.velocity[1]`` -> ['obstacles', 0, 'motion', 'velocity', 1]."""
    if not _PATH.fullmatch(path):
        raise ValueError(f"{path!r} is not a field path like obstacles[0].motion.velocity[1]")
    return [int(m.group(1)) if m.group(1) else m.group(0) for m in _TOKEN.finditer(path)]


def set_path(data: dict, path: str, value: Any, prefix: str = "vary.", create: bool = False) -> None:
    """Set ``path`` in a scenario mapping; the last key may be new, and with ``create`` so may
    the sections (mappings) on the way. Errors read ``<prefix><path>: ...``."""
    try:
        tokens = parse_path(path)
    except ValueError as exc:
        raise ScenarioError(f"{prefix}{path}: {exc}") from None
    node = data
    for j, tok in enumerate(tokens):
        last = j == len(tokens) - 1
        where = path if last else _render(tokens[: j + 1])
        if isinstance(tok, int):
            if not isinstance(node, list) or tok >= len(node):
                raise ScenarioError(f"{prefix}{path}: the base scenario has no {where}")
        elif not isinstance(node, dict) or (tok not in node and not last and not create):
            raise ScenarioError(f"{prefix}{path}: the base scenario has no {where}")
        if last:
            node[tok] = value
        else:
            node = node.setdefault(tok, {}) if create and isinstance(tok, str) else node[tok]


def _render(tokens) -> str:
    return "".join(f"[{t}]" if isinstance(t, int) else (f".{t}" if k else t) for k, t in enumerate(tokens))


# -- the sweep ---------------------------------------------------------------------
class Sweep:
    """A validated sweep: the base scenario's raw mapping plus the distributions."""

    def __init__(self, spec: SweepSpec, base_data: dict, source: Path):
        self.spec, self.base_data, self.source = spec, base_data, source
        self.grid = [(p, d.grid) for p, d in spec.vary.items() if isinstance(d, Grid)]
        for p in spec.vary:
            try:
                parse_path(p)
            except ValueError as exc:
                raise ScenarioError(f"{source}: vary: {exc}") from None
        for label in spec.labels:  # every path exists, the first draw validates, and so does every filter
            self.scenario(0, label)

    @property
    def name(self) -> str:
        return self.spec.name

    def params(self, i: int) -> dict[str, Any]:
        """The values run i takes, in the order the fields are written."""
        rng = np.random.default_rng([self.spec.seed, i])
        cell, grid = i, {}
        for path, values in self.grid:
            grid[path] = values[cell % len(values)]
            cell //= len(values)
        out = {p: grid[p] if isinstance(d, Grid) else d.draw(rng, i) for p, d in self.spec.vary.items()}
        if "seed" not in out:
            out["seed"] = run_seed(self.spec.seed, i)
        return out

    def scenario(self, i: int, filter_label: str):
        from c3bf_mj.scenario import parse_scenario

        data = self.scene_data(i)
        data.setdefault("filter", {}).update(filter_fields(self.spec, filter_label))
        return parse_scenario(data, f"{self.source} run {i}")

    def scene_data(self, i: int) -> dict:
        """Run i's scenario mapping before its filter is set: the draws, then the traffic."""
        data = json.loads(json.dumps(self.base_data))  # deep copy of plain data
        for path, value in self.params(i).items():
            set_path(data, path, value)
        if self.spec.traffic is not None:
            rng = np.random.default_rng([self.spec.seed, i, TRAFFIC_STREAM])
            data["obstacles"] = generate(self.spec.traffic, data, rng, f"{self.source} run {i}: traffic")
        data["name"] = f"{self.spec.name}_{i:05d}"
        return data

    def on_plant(self, plant: str) -> "Sweep":
        """This sweep with every run on ``plant`` (kinematic | mujoco)."""
        return Sweep(self.spec, {**self.base_data, "plant": plant}, self.source)

    def jobs(self, runs: int | None = None) -> list[tuple[int, str]]:
        n = self.spec.runs if runs is None else runs
        return [(i, f) for i in range(n) for f in self.spec.labels]

    def validate(self, runs: int | None = None) -> None:
        """Draw and validate every run's scenario; ScenarioError naming the first bad run and field."""
        for i in range(self.spec.runs if runs is None else runs):
            self.scenario(i, self.spec.labels[0])  # the filter cannot make a draw invalid (checked on run 0)


def run_seed(seed: int, i: int) -> int:
    """The scenario ``seed`` of run i: the first word of child i of ``SeedSequence(seed)``."""
    return int(np.random.SeedSequence(seed, spawn_key=(i,)).generate_state(1)[0])


def load_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file; raises ScenarioError naming the field."""
    from c3bf_mj.scenario import parse_scenario, read_yaml_mapping, validate

    path = Path(path)
    data = read_yaml_mapping(path, "sweep")
    spec = validate(SweepSpec, data, str(path))
    base = (path.parent / spec.base).resolve()
    if not base.is_file():
        raise ScenarioError(f"{path}: base: cannot read {spec.base} (resolved to {base})")
    base_data = read_yaml_mapping(base)
    parse_scenario(base_data, str(base))  # the base itself must be valid
    return Sweep(spec, base_data, path)


# -- one run, in whatever process ------------------------------------------------
def run_one(sweep: Sweep, i: int, filter_type: str, recordings: Path | None) -> dict:
    """Row (deterministic fields) and timing of run i with ``filter_type``; never raises."""
    from c3bf_mj.runner import run

    row: dict[str, Any] = {"run": i, "filter": filter_type}
    row.update(sweep.params(i))
    t0 = time.perf_counter()
    try:
        scn = sweep.scenario(i, filter_type)
        s = run(scn).summary
        row.update(status="ok", error="", **{k: s[k] for k in SUMMARY_FIELDS}, expected=scn.expected_behavior)
        failure = s["contacts"] > 0 or s["margin_breaches"] > 0
        if failure and recordings is not None and filter_type != "none":
            from c3bf_mj.recording import RecordingSink

            recordings.mkdir(parents=True, exist_ok=True)
            run(scn, RecordingSink(recordings / f"run_{i:05d}_{filter_type}.rrd"))
        timing = {"wall_s": time.perf_counter() - t0, "solve_p99_us": s["solve_us"]["p99"]}
    except Exception as exc:  # a failed run is a row, not a failed sweep
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}".replace("\n", " "))
        row.update({k: "" for k in CSV_FIELDS})
        timing = {"wall_s": time.perf_counter() - t0, "solve_p99_us": ""}
    return {"row": row, "timing": {"run": i, "filter": filter_type, **timing}}


# -- execution ---------------------------------------------------------------------
def execute(sweep: Sweep, out: Path, workers: int = 1, runs: int | None = None, scheduler: str | None = None,
            progress: bool = True) -> Path:
    """Run the sweep and write ``out/<name>/`` (runs.csv, timings.csv, aggregate.json).
    Every run's scenario is validated first: a bad draw raises before anything is written."""
    sweep.validate(runs)
    folder = Path(out) / sweep.name
    writable_folder(folder.parent)  # fail before any run if the results cannot be written
    recordings = folder / "recordings" if sweep.spec.keep_recordings else None
    jobs = sweep.jobs(runs)
    bar = _progress(len(jobs), sweep.name, progress)
    results: list[dict] = []

    def collect(res: dict) -> None:
        results.append(res)
        contacts = sum(1 for r in results if r["row"]["filter"] != "none" and (r["row"]["contacts"] or 0) > 0)
        failed = sum(r["row"]["status"] != "ok" for r in results)
        bar.set_postfix(contacts=contacts, failed=failed)
        bar.update(1)

    if scheduler is None and workers <= 1:
        for i, f in jobs:
            collect(run_one(sweep, i, f, recordings))
    else:
        _execute_dask(sweep, jobs, recordings, workers, scheduler, collect)
    bar.close()
    results.sort(key=lambda r: (r["row"]["run"], r["row"]["filter"]))
    folder.mkdir(exist_ok=True)
    write_csv(folder / "runs.csv", [r["row"] for r in results])
    write_csv(folder / "timings.csv", [r["timing"] for r in results])
    aggregate = aggregate_rows([r["row"] for r in results], [r["timing"] for r in results])
    aggregate.update(sweep=sweep.name, spec=str(sweep.source), runs=len(jobs), seed=sweep.spec.seed)
    (folder / "aggregate.json").write_text(json.dumps(aggregate, indent=2) + "\n")
    return folder


def _execute_dask(sweep, jobs, recordings, workers, scheduler, collect) -> None:
    import logging

    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
    try:
        with Client(cluster if cluster is not None else scheduler, timeout="10s") as client:
            futures = {client.submit(run_one, sweep, i, f, recordings, pure=False): (i, f) for i, f in jobs}
            for fut in as_completed(futures):
                i, f = futures[fut]
                try:
                    collect(fut.result())
                except Exception as exc:  # the worker died (KilledWorker) or could not run it
                    row = {"run": i, "filter": f, **sweep.params(i), "status": "failed",
                           "error": f"{type(exc).__name__}: {exc}".replace("\n", " "), **{k: "" for k in CSV_FIELDS}}
                    collect({"row": row, "timing": {"run": i, "filter": f, "wall_s": "", "solve_p99_us": ""}})
    except OSError as exc:
        raise C3BFError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    finally:
        if cluster is not None:
            cluster.close()


def _progress(total: int, name: str, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc=name, unit="run", disable=not enabled, file=sys.stderr, dynamic_ncols=True)
