"""The study on the client: the files the workers need, the checks made before any sample,
the samples still missing, the run on a Dask client (or serially) and its results file."""

import csv
import difflib
import hashlib
import math
import pathlib
import subprocess
import sys
import tempfile

import cloudpickle
import numpy as np
from fmpy import read_model_description
from tqdm import tqdm

from . import worker
from .. import engine_cli
from ..paths import ROOT
from .design import design_matrix
from .spec import QUANTITIES, SpecError, VERSION, spec_hash
from .worker import run_batch


def by_value(function):
    """`function` as a closure, which pickle cannot name: Dask then pickles the task with
    cloudpickle, which takes the functions of a module registered by value (`worker`)
    by value too. Submitted as it is, `function` would go by name, inside Dask's task,
    and a worker without the project could not import it."""
    def on_worker(*args):
        return function(*args)
    return on_worker


def batch_size(quantities, samples, workers):
    """Samples per task. v_H alone takes 20 ms, so a task carries up to 48 of them (about
    1 s) and the round trips of scheduler and client stop dominating (measured on two
    cores: 16 per task gave 1.75 times the one-worker throughput, 48 gave 1.87), but
    never so many that a worker would get fewer than four tasks. The other quantities
    take seconds each: one per task."""
    if {QUANTITIES[q] for q in quantities} != {"linear"}:
        return 1
    return max(1, min(48, math.ceil(samples / (4 * max(1, workers)))))


def payload_of(spec):
    """The files every worker needs, read once on the client."""
    files = {"bogie": ROOT / "target" / "release" / "bogie", "table": pathlib.Path(spec["table"])}
    if any(QUANTITIES[q] == "fmu" for q in spec["quantities"]):
        files["fmu"] = ROOT / "dist" / "CooperriderBogie.fmu"
    payload = {}
    for key, path in files.items():
        if not path.is_file():
            raise SpecError(f"{path} is missing (scripts/study builds it; run it rather than study.py)")
        data = path.read_bytes()
        payload[key] = (path.name, data, hashlib.sha256(data).hexdigest())
    return payload


def check_table(table):
    """The contact table as the engine's reader reads it (`bogie table compare T T`),
    before any sample: a table it refuses failed every sample, one by one, after being
    shipped to every worker."""
    fault = engine_cli.table_fault(table)
    if fault is not None:
        raise SpecError(f"table: {fault}")


def check_parameter_names(spec, matrix):
    """Every parameter the SPEC varies is one the model takes, asked of what runs the
    samples (`bogie`'s --set for the critical speeds, the FMU's model description for
    the time-domain quantities), so that a misspelt name fails the study at once with
    the model's suggestions, not each of its samples."""
    kinds = {QUANTITIES[q] for q in spec["quantities"]}
    names = list(spec["parameters"])
    if kinds & {"linear", "stability"}:
        # A millisecond of motion at the first sample's values: --set checks every name
        # before anything runs.
        sets = [a for n, v in zip(names, matrix[0]) for a in ("--set", f"{n}={float(v)!r}")]
        with tempfile.TemporaryDirectory() as folder:
            run = subprocess.run([str(ROOT / "target" / "release" / "bogie"), "simulate", "--t-end", "0.001",
                                  "--table", spec["table"], "--out", str(pathlib.Path(folder) / "check.csv"),
                                  *sets], capture_output=True, text=True)
        unknown = [line for line in run.stderr.splitlines() if "unknown parameter" in line]
        if unknown:
            raise SpecError(f"parameters: {unknown[0].removeprefix('bogie: error: ')}")
    if "fmu" in kinds:
        md = read_model_description(str(ROOT / "dist" / "CooperriderBogie.fmu"))
        settable = [v.name for v in md.modelVariables
                    if v.type == "Real" and v.causality in ("parameter", "input")]
        for name in names:
            if name not in settable:
                near = difflib.get_close_matches(name, settable, n=5)
                raise SpecError(f"parameters.{name}: the FMU has no Real parameter or input '{name}'"
                                + (f" (did you mean {', '.join(near)}?)" if near else ""))


def columns_of(spec):
    # `bounds`: a quantity the analysis bounds instead of giving (v_S above the search's
    # top), a result and no failure; `error`: the parts that failed, and why.
    return (["sample"] + list(spec["parameters"]) + spec["quantities"]
            + ["bounds", "error", "seconds", "table", "table_sha256", "version", "spec"])


def finished_samples(results, spec, retry_failed):
    """Sample indices already in `results` (a failed one too, unless retried); refuses a
    file written for another SPEC."""
    if not results.is_file():
        return set()
    with open(results, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != columns_of(spec):
            raise SpecError(f"{results}: its columns are not this SPEC's; use another --out")
        done = set()
        for row in reader:
            if row["spec"] != spec_hash(spec):
                raise SpecError(f"{results}: written for another version of the SPEC ({row['spec']}); use another --out")
            if retry_failed and row["error"]:
                continue
            done.add(int(row["sample"]))
    return done


def run_study(spec, out, client=None, limit=None, retry_failed=False, on_result=None, progress=True):
    """Runs the missing samples of `spec` and appends them to out/results.csv. Without a
    client the samples run here, one after the other (the serial reference). Returns the
    number of samples computed now."""
    if "tables" in spec:
        raise SpecError("tables: run_study takes one table; run each of study_per_table(spec, out)")
    matrix = design_matrix(spec)
    check_table(spec["table"])
    payload = payload_of(spec)
    check_parameter_names(spec, matrix)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = out / "results.csv"
    done = finished_samples(results, spec, retry_failed)
    todo = [k for k in range(len(matrix)) if k not in done]
    if limit is not None:
        todo = todo[:limit]
    table_sha = payload["table"][2]
    names = list(spec["parameters"])
    extra = {"table": spec["table"], "table_sha256": table_sha, "version": VERSION, "spec": spec_hash(spec)}
    new_file = not results.is_file()
    bar = tqdm(total=len(matrix), initial=len(done),
               desc=spec["name"], unit="sample", disable=None if progress else True, file=sys.stderr)
    computed = 0
    with open(results, "a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns_of(spec))
        if new_file:
            writer.writeheader()
        q, speed, duration = spec["quantities"], spec["speed"], spec["duration"]
        timeout = spec["sample_timeout"]
        workers = 1 if client is None else len(client.scheduler_info()["workers"])
        size = batch_size(q, len(todo), workers)
        batches = [[(k, matrix[k]) for k in todo[i:i + size]] for i in range(0, len(todo), size)]
        if client is None:
            outcomes = (o for b in batches for o in run_batch(payload, b, names, q, speed, duration, timeout))
        else:
            from distributed import as_completed

            # The workers get the sample's functions from here, by value, and need no
            # copy of the project (`worker`'s text).
            cloudpickle.register_pickle_by_value(worker)
            task = by_value(run_batch)
            # One object under a fresh key (a scattered dict would name its data by the
            # dict's keys, shared by every study on this client).
            [shared] = client.scatter([payload], broadcast=True, hash=False)
            futures = [client.submit(task, shared, b, names, q, speed, duration, timeout,
                                     key=f"samples-{spec_hash(spec)}-{b[0][0]}", retries=3, pure=False)
                       for b in batches]
            outcomes = (o for future in as_completed(futures) for o in future.result())
        for outcome in outcomes:
            writer.writerow({**outcome, **extra})
            f.flush()
            computed += 1
            bar.update(1)
            if on_result is not None:
                on_result(outcome)
    bar.close()
    return computed


def read_results(out, spec):
    with open(pathlib.Path(out) / "results.csv", newline="") as f:
        rows = sorted(csv.DictReader(f), key=lambda r: int(r["sample"]))
    names = list(spec["parameters"])
    x = np.array([[float(r[n]) for n in names] for r in rows]) if rows else np.zeros((0, len(names)))
    y = {q: np.array([float(r[q]) if r[q] not in ("", "None") else np.nan for r in rows]) for q in spec["quantities"]}
    return rows, x, y
