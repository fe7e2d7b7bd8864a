"""Parameter studies of the Cooperrider bogie on Dask: sensitivity and uncertainty of
the critical speeds and of time-domain quantities.

A study is described by a SPEC file (TOML or YAML): the parameters with their ranges or
distributions, the design (full factorial, Latin hypercube, Sobol/Saltelli or Morris,
through SALib), the quantities, the contact table (or a list of tables: the same design
on each, in OUT/TABLE-STEM/) and the number of samples. Each sample
is one task: `bogie stability --json --set ...` for the characteristic speeds, the FMU
through FMPy for the time-domain quantities. Tasks run on a Dask cluster: a LocalCluster
on all cores by default, or an existing one (--scheduler tcp://HOST:PORT); the workers
get the binary, the FMU and the table from the client. Results are appended to
OUT/results.csv as they arrive; an interrupted study resumes without recomputing a
finished sample; a failed sample is recorded with its error. At the end OUT/summary.json
holds the statistics and the Sobol (or Morris) indices, and OUT/*.png the plots.
"""

import argparse
import csv
import hashlib
import json
import math
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

import cli_args

ROOT = pathlib.Path(__file__).resolve().parent.parent
VERSION = "0.1.0"  # Cargo.toml's package version, recorded with every result

# quantity -> (how it is computed, the JSON field or measure)
QUANTITIES = {
    "v_H": "linear",
    "hunting_frequency": "linear",
    "v_C": "stability",
    "v_C_ramp": "stability",
    "v_C_ramp_decayed": "stability",
    "v_S": "stability",
    "amplitude": "fmu",
    "max_Y_over_Q": "fmu",
}
# The longest a sample's `bogie stability` may run [s]: about a hundred times a whole
# analysis at sensible parameters (3-6 s on one core). Extreme values can make the model
# stiff enough for hours of explicit steps; such a sample is recorded as failed.
DEFAULT_SAMPLE_TIMEOUT = 600.0
DESIGNS = ("full_factorial", "latin_hypercube", "sobol", "morris")
DISTRIBUTIONS = {"uniform": "unif", "normal": "norm", "triangular": "triang", "lognormal": "lognorm"}


class SpecError(ValueError):
    """A malformed SPEC: the message names the field."""


# ---------------------------------------------------------------------------------
# The SPEC
# ---------------------------------------------------------------------------------

def read_spec(path):
    path = pathlib.Path(path)
    # /dev/zero would be read until memory ran out, a pipe waited on for ever.
    if path.exists() and not path.is_file():
        raise SpecError(f"{path}: cannot be read: it is not a regular file")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise SpecError(f"{path}: cannot be read: {e}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        column = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise SpecError(f"{path}: line {line}: is not UTF-8 text: byte 0x{data[e.start]:02x} at column "
                        f"{column} is not valid UTF-8") from None
    try:
        if path.suffix in (".yaml", ".yml"):
            import yaml
            raw = yaml.safe_load(text)
        else:
            import tomllib
            raw = tomllib.loads(text)
    except Exception as e:  # the parsers' own messages say where
        raise SpecError(f"{path}: not valid {'YAML' if path.suffix in ('.yaml', '.yml') else 'TOML'}: {e}")
    return validate_spec(raw, base=path.parent)


def _number(value, field):
    if isinstance(value, str):
        # PyYAML reads YAML 1.1, where 3.0e6 (no sign in the exponent) is a string.
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(f"{field}: {value!r} is not a finite number")
    return float(value)


def validate_spec(raw, base=pathlib.Path(".")):
    """The SPEC as a plain dict with defaults filled in; every problem names its field."""
    if not isinstance(raw, dict):
        raise SpecError("the SPEC must be a table of fields")
    known = {"name", "quantities", "samples", "seed", "table", "tables", "design", "parameters", "speed",
             "duration", "sample_timeout"}
    for key in raw:
        if key not in known:
            raise SpecError(f"{key}: unknown field (known: {', '.join(sorted(known))})")
    name = raw.get("name", "study")
    # The results go to out/study-NAME: a name that is no plain folder name would put
    # them elsewhere (a '/' in it, '..') or fail late.
    if not isinstance(name, str) or re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_. -]*", name) is None:
        raise SpecError(f"name: {name!r} must be a plain folder name (letters, digits, '_', '-', '.', "
                        "spaces; the results go to out/study-NAME)")
    spec = {"name": name}
    quantities = raw.get("quantities")
    if not isinstance(quantities, list) or not quantities:
        raise SpecError("quantities: a non-empty list is required, e.g. [\"v_H\"]")
    for q in quantities:
        if q not in QUANTITIES:
            raise SpecError(f"quantities: unknown quantity {q!r} (known: {', '.join(QUANTITIES)})")
    spec["quantities"] = list(quantities)
    samples = raw.get("samples")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise SpecError(f"samples: {samples!r} must be a positive integer")
    spec["samples"] = samples
    seed = raw.get("seed", 1)
    # numpy's generators, which SALib seeds, take non-negative integers only.
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"seed: {seed!r} must be an integer >= 0")
    spec["seed"] = seed
    def table_path(table, field):
        if not isinstance(table, str):
            raise SpecError(f"{field}: {table!r} must be a path")
        path = (base / table) if not os.path.isabs(table) else pathlib.Path(table)
        if not path.is_file():
            raise SpecError(f"{field}: {path} does not exist")
        return str(path.resolve())

    table, tables = raw.get("table"), raw.get("tables")
    if table is not None and tables is not None:
        raise SpecError("tables: give either table (one) or tables (a list), not both")
    if tables is not None:
        # The same design on each table: one sub-study per table (see study_per_table).
        if not isinstance(tables, list) or not tables:
            raise SpecError("tables: a non-empty list of contact table paths is required")
        spec["tables"] = [table_path(t, f"tables[{k}]") for k, t in enumerate(tables)]
        if len(set(spec["tables"])) != len(spec["tables"]):
            raise SpecError("tables: a table is listed twice")
    elif table is None:
        spec["table"] = str(ROOT / "resources" / "rsgeo.dat")
    else:
        spec["table"] = table_path(table, "table")
    spec["speed"] = _number(raw.get("speed", 135.0), "speed")
    if spec["speed"] <= 0:
        raise SpecError(f"speed: {spec['speed']} must be > 0")
    spec["duration"] = _number(raw.get("duration", 10.0), "duration")
    if spec["duration"] <= 1.0:
        raise SpecError(f"duration: {spec['duration']} s must be > 1 (the last second is measured)")
    if any(QUANTITIES[q] == "fmu" for q in spec["quantities"]):
        import preflight
        try:
            # fmu_quantities keeps the time and five outputs every millisecond.
            preflight.samples_fit(spec["duration"] / 1e-3 + 1, 6, f"duration: {spec['duration']:g} s of a "
                                  "sample's run, sampled every 1 ms")
        except preflight.PreflightError as e:
            raise SpecError(str(e)) from None
    spec["sample_timeout"] = _number(raw.get("sample_timeout", DEFAULT_SAMPLE_TIMEOUT), "sample_timeout")
    if not spec["sample_timeout"] > 0:
        raise SpecError(f"sample_timeout: {spec['sample_timeout']} s must be > 0")

    design = raw.get("design", {})
    if not isinstance(design, dict):
        raise SpecError("design: must be a table with a method")
    method = design.get("method")
    if method not in DESIGNS:
        raise SpecError(f"design.method: {method!r} is not one of {', '.join(DESIGNS)}")
    for key in design:
        if key not in ("method", "levels", "second_order"):
            raise SpecError(f"design.{key}: unknown field (known: method, levels, second_order)")
    levels = design.get("levels", 4)
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 2:
        raise SpecError(f"design.levels: {levels!r} must be an integer >= 2")
    spec["design"] = {"method": method, "levels": levels,
                      "second_order": bool(design.get("second_order", False))}

    parameters = raw.get("parameters")
    if not isinstance(parameters, dict) or not parameters:
        raise SpecError("parameters: at least one parameter is required, e.g. [parameters.k1] range = [1.6e6, 2.0e6]")
    spec["parameters"] = {}
    for name, p in parameters.items():
        field = f"parameters.{name}"
        if not isinstance(p, dict):
            raise SpecError(f"{field}: must be a table (range = [low, high], or distribution = ...)")
        distribution = p.get("distribution", "uniform")
        if distribution not in DISTRIBUTIONS:
            raise SpecError(f"{field}.distribution: {distribution!r} is not one of {', '.join(DISTRIBUTIONS)}")
        if distribution == "uniform":
            bounds = p.get("range")
            if not isinstance(bounds, list) or len(bounds) != 2:
                raise SpecError(f"{field}.range: [low, high] is required for a uniform parameter")
            low, high = (_number(v, f"{field}.range") for v in bounds)
            if not low < high:
                raise SpecError(f"{field}.range: low {low} must be below high {high}")
            spec["parameters"][name] = {"distribution": "uniform", "bounds": [low, high]}
        elif distribution in ("normal", "lognormal"):
            mean = _number(p.get("mean"), f"{field}.mean")
            std = _number(p.get("std"), f"{field}.std")
            if std <= 0:
                raise SpecError(f"{field}.std: {std} must be > 0")
            spec["parameters"][name] = {"distribution": distribution, "bounds": [mean, std]}
        else:  # triangular: SALib's [low, high, peak as a fraction of the width]
            bounds = p.get("range")
            peak = _number(p.get("mode"), f"{field}.mode")
            if not isinstance(bounds, list) or len(bounds) != 2:
                raise SpecError(f"{field}.range: [low, high] is required for a triangular parameter")
            low, high = (_number(v, f"{field}.range") for v in bounds)
            if not low < peak < high:
                raise SpecError(f"{field}.mode: {peak} must lie inside the range")
            spec["parameters"][name] = {"distribution": "triangular",
                                        "bounds": [low, high, (peak - low) / (high - low)]}
        if spec["design"]["method"] == "full_factorial" and distribution != "uniform":
            raise SpecError(f"{field}.distribution: a full factorial design needs ranges, not a {distribution} distribution")
    rows, rule = design_size(spec)
    if rows > MAX_SAMPLES:
        field = "design.levels" if spec["design"]["method"] == "full_factorial" else "samples"
        raise SpecError(f"{field}: the {spec['design']['method']} design would have {rows:.3g} samples ({rule}); "
                        f"a study has at most {MAX_SAMPLES:,}")
    return spec


# The most samples a study may have: 10 million take 2.3 days on one core at v_H's
# 20 ms each, and years at the seconds of the other quantities. A design beyond it is a
# typo, and SALib or numpy would fail on it late, or run out of memory building it.
MAX_SAMPLES = 10_000_000


def design_size(spec):
    """How many samples (rows of the design matrix) the SPEC's design has, and the rule."""
    n, d = spec["samples"], len(spec["parameters"])
    method = spec["design"]["method"]
    if method == "sobol":
        if spec["design"]["second_order"]:
            return n * (2 * d + 2), f"N·(2D+2) with N = {n}, D = {d}"
        return n * (d + 2), f"N·(D+2) with N = {n}, D = {d}"
    if method == "morris":
        return n * (d + 1), f"N·(D+1) with N = {n}, D = {d}"
    if method == "latin_hypercube":
        return n, f"N = {n}"
    levels = spec["design"]["levels"]
    return levels ** d, f"levels^D with {levels} levels, D = {d}"


def study_per_table(spec, out):
    """[(spec, folder)]: the study itself, or with `tables` one sub-study per table, each
    in OUT/TABLE-STEM/ with its own results, summary and plots."""
    if "tables" not in spec:
        return [(spec, pathlib.Path(out))]
    stems = [pathlib.Path(t).stem for t in spec["tables"]]
    folders = [stem if stems.count(stem) == 1 else f"{k}-{stem}" for k, stem in enumerate(stems)]
    others = {k: v for k, v in spec.items() if k != "tables"}
    return [({**others, "table": t}, pathlib.Path(out) / folder) for t, folder in zip(spec["tables"], folders)]


def spec_hash(spec):
    """What identifies a study's results: the SPEC but its sample_timeout, which decides
    only whether a sample finishes, never its values."""
    identity = {k: v for k, v in spec.items() if k != "sample_timeout"}
    return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:16]


def problem_of(spec):
    names = list(spec["parameters"])
    return {
        "num_vars": len(names),
        "names": names,
        "bounds": [spec["parameters"][n]["bounds"] for n in names],
        "dists": [DISTRIBUTIONS[spec["parameters"][n]["distribution"]] for n in names],
    }


def design_matrix(spec):
    """The samples, one row per task, in a fixed order (the same for the same SPEC)."""
    import numpy as np
    problem = problem_of(spec)
    method, n = spec["design"]["method"], spec["samples"]
    if method == "sobol":
        from SALib.sample import sobol
        return sobol.sample(problem, n, calc_second_order=spec["design"]["second_order"], seed=spec["seed"])
    if method == "morris":
        from SALib.sample import morris
        return morris.sample(problem, n, num_levels=spec["design"]["levels"], seed=spec["seed"])
    if method == "latin_hypercube":
        from SALib.sample import latin
        return latin.sample(problem, n, seed=spec["seed"])
    # Full factorial: `levels` equidistant values per parameter (samples is ignored).
    import itertools
    axes = [np.linspace(lo, hi, spec["design"]["levels"]) for lo, hi in problem["bounds"]]
    return np.array(list(itertools.product(*axes)))


# ---------------------------------------------------------------------------------
# One sample (runs on a worker)
# ---------------------------------------------------------------------------------

def materialise(payload):
    """Writes the client's files (binary, table, FMU) to a cache folder of this machine,
    once per content, and returns their paths."""
    paths = {}
    for key, (name, data, digest) in payload.items():
        folder = pathlib.Path(tempfile.gettempdir()) / f"cooperrider-study-{digest[:16]}"
        target = folder / name
        if not target.is_file():
            folder.mkdir(parents=True, exist_ok=True)
            partial = folder / f".{name}.{os.getpid()}"
            partial.write_bytes(data)
            partial.chmod(0o755)
            partial.replace(target)
        paths[key] = str(target)
    return paths


def run_bogie(binary, args, timeout):
    """The JSON report of `bogie stability`, within `timeout` seconds. A report whose parts
    failed only in part (its "errors" name them) is returned as it is: the parts that
    worked are results."""
    try:
        run = subprocess.run([binary, *args], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"bogie {args[0]} did not finish within the sample_timeout of {timeout:g} s") from None
    if run.returncode != 0:
        try:
            report = json.loads(run.stdout)
        except ValueError:
            report = None
        if isinstance(report, dict) and report.get("errors"):
            return report
        # Not engine_cli.error_line: this runs on the workers, which get the study's own
        # functions from the client (pickled by value, as __main__'s are) but not
        # scripts/ to import from on a remote machine. "error:" also keeps clap's
        # one-line "error: unexpected argument …" without its usage text.
        lines = [line for line in run.stderr.splitlines() if "error:" in line] or run.stderr.splitlines()[-1:]
        raise RuntimeError(lines[-1] if lines else f"bogie exited with {run.returncode}")
    return json.loads(run.stdout)


# The quantity that each failed part of `bogie stability` leaves without a value.
PART_OF = {"v_C": "v_C", "v_C_ramp": "v_C_ramp", "v_C_ramp_decayed": "v_C_ramp", "v_S": "v_S"}


def fmu_quantities(fmu, table, values, speed, duration):
    """Settled amplitude of the front wheelset and the largest |Y/Q| over the last
    second of a run at `speed` from the spec's 1 mm disturbance."""
    import numpy as np
    from fmpy import simulate_fmu
    wheels = [f"{w}.{s}.Y_over_Q" for w in ("front", "rear") for s in ("left", "right")]
    start = dict(values)
    start["V"] = speed
    start["contact_table"] = table
    result = simulate_fmu(fmu, stop_time=duration, output_interval=1e-3, start_values=start,
                          output=["front.y"] + wheels)
    late = result["time"] >= duration - 1.0
    y = result["front.y"][late]
    return {"amplitude": float(0.5 * (y.max() - y.min())),
            "max_Y_over_Q": float(max(np.abs(result[w][late]).max() for w in wheels))}


def run_batch(payload, batch, names, quantities, speed, duration, timeout):
    """One task: several samples, [(index, row), ...], one after the other."""
    return [run_sample(payload, k, names, row, quantities, speed, duration, timeout) for k, row in batch]


def batch_size(quantities, samples, workers):
    """Samples per task. v_H alone takes 20 ms, so a task carries up to 48 of them (about
    1 s) and the round trips of scheduler and client stop dominating (measured on two
    cores: 16 per task gave 1.75 times the one-worker throughput, 48 gave 1.87), but
    never so many that a worker would get fewer than four tasks. The other quantities
    take seconds each: one per task."""
    if {QUANTITIES[q] for q in quantities} != {"linear"}:
        return 1
    return max(1, min(48, math.ceil(samples / (4 * max(1, workers)))))


def run_sample(payload, sample, names, row, quantities, speed, duration, timeout):
    """One task: the quantities at one parameter set. Failures are results too."""
    started = time.perf_counter()
    values = dict(zip(names, (float(v) for v in row)))
    out = {"sample": sample, **values, "error": ""}
    try:
        paths = materialise(payload)
        sets = [a for n, v in values.items() for a in ("--set", f"{n}={v!r}")]
        kinds = {QUANTITIES[q] for q in quantities}
        # One thread per sample: the samples are what runs in parallel.
        common = ["stability", "--json", "--threads", "1", "--table", paths["table"], *sets]
        if "linear" in kinds and "stability" not in kinds:
            report = run_bogie(paths["bogie"], [*common, "--linear-only"], timeout)
        elif "stability" in kinds:
            report = run_bogie(paths["bogie"], common, timeout)
        else:
            report = {}
        measured = {
            "v_H": report.get("v_H"),
            "hunting_frequency": report.get("hunting_frequency_hz"),
            "v_C": sum(report["v_C"]) / 2 if report.get("v_C") else None,
            "v_C_ramp": report.get("v_C_ramp"),
            "v_C_ramp_decayed": report.get("v_C_ramp_decayed"),
            "v_S": sum(report["v_S"]) / 2 if report.get("v_S") else None,
        }
        if "fmu" in kinds:
            measured.update(fmu_quantities(paths["fmu"], paths["table"], values, speed, duration))
        for q in quantities:
            out[q] = measured[q]
        # Parts of the analysis that failed: their quantities stay empty, the error is
        # recorded, and the others count.
        errors = report.get("errors") or {}
        failed = [f"{q}: {errors[PART_OF[q]]}" for q in quantities if PART_OF.get(q) in errors]
        out["error"] = "; ".join(failed)
    except Exception as e:  # recorded with the sample, never stops the study
        out["error"] = str(e).replace("\n", " ")
        for q in quantities:
            out[q] = None
    out["seconds"] = time.perf_counter() - started
    return out


# ---------------------------------------------------------------------------------
# The study (runs on the client)
# ---------------------------------------------------------------------------------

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
    import engine_cli
    fault = engine_cli.table_fault(table)
    if fault is not None:
        raise SpecError(f"table: {fault}")


def check_parameter_names(spec, matrix):
    """Every parameter the SPEC varies is one the model takes, asked of what runs the
    samples (`bogie`'s --set for the critical speeds, the FMU's model description for
    the time-domain quantities), so that a misspelt name fails the study at once with
    the model's suggestions, not each of its samples."""
    import difflib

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
        from fmpy import read_model_description
        md = read_model_description(str(ROOT / "dist" / "CooperriderBogie.fmu"))
        settable = [v.name for v in md.modelVariables
                    if v.type == "Real" and v.causality in ("parameter", "input")]
        for name in names:
            if name not in settable:
                near = difflib.get_close_matches(name, settable, n=5)
                raise SpecError(f"parameters.{name}: the FMU has no Real parameter or input '{name}'"
                                + (f" (did you mean {', '.join(near)}?)" if near else ""))


def columns_of(spec):
    return (["sample"] + list(spec["parameters"]) + spec["quantities"]
            + ["error", "seconds", "table", "table_sha256", "version", "spec"])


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
    from tqdm import tqdm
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
            # One object under a fresh key (a scattered dict would name its data by the
            # dict's keys, shared by every study on this client).
            [shared] = client.scatter([payload], broadcast=True, hash=False)
            futures = [client.submit(run_batch, shared, b, names, q, speed, duration, timeout,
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
    import numpy as np
    with open(pathlib.Path(out) / "results.csv", newline="") as f:
        rows = sorted(csv.DictReader(f), key=lambda r: int(r["sample"]))
    names = list(spec["parameters"])
    x = np.array([[float(r[n]) for n in names] for r in rows]) if rows else np.zeros((0, len(names)))
    y = {q: np.array([float(r[q]) if r[q] not in ("", "None") else np.nan for r in rows]) for q in spec["quantities"]}
    return rows, x, y


def summarise(spec, out):
    """OUT/summary.json and the plots, from OUT/results.csv."""
    import numpy as np
    rows, x, y = read_results(out, spec)
    matrix = design_matrix(spec)
    names = list(spec["parameters"])
    summary = {"name": spec["name"], "samples": len(matrix), "finished": len(rows),
               "failed": [{"sample": int(r["sample"]), "error": r["error"]} for r in rows if r["error"]],
               "table": spec["table"], "table_sha256": rows[0]["table_sha256"] if rows else None,
               "version": VERSION, "quantities": {}}
    for q, values in y.items():
        ok = values[np.isfinite(values)]
        entry = {"count": int(ok.size)}
        if ok.size:
            entry.update(mean=float(ok.mean()), std=float(ok.std(ddof=1)) if ok.size > 1 else 0.0,
                         quantiles={p: float(np.quantile(ok, float(p))) for p in ("0.05", "0.25", "0.5", "0.75", "0.95")})
        complete = len(rows) == len(matrix) and ok.size == len(matrix)
        if complete and spec["design"]["method"] == "sobol":
            from SALib.analyze import sobol
            s = sobol.analyze(problem_of(spec), values, calc_second_order=spec["design"]["second_order"],
                              seed=spec["seed"])
            entry["sobol"] = {n: {"S1": float(s["S1"][i]), "S1_conf": float(s["S1_conf"][i]),
                                  "ST": float(s["ST"][i]), "ST_conf": float(s["ST_conf"][i])}
                              for i, n in enumerate(names)}
        elif complete and spec["design"]["method"] == "morris":
            from SALib.analyze import morris
            s = morris.analyze(problem_of(spec), matrix, values, num_levels=spec["design"]["levels"],
                               seed=spec["seed"])
            entry["morris"] = {n: {"mu_star": float(s["mu_star"][i]), "mu_star_conf": float(s["mu_star_conf"][i]),
                                   "sigma": float(s["sigma"][i])} for i, n in enumerate(names)}
        elif spec["design"]["method"] in ("sobol", "morris"):
            entry["indices"] = "not computed: the study is incomplete or some samples failed"
        summary["quantities"][q] = entry
    (pathlib.Path(out) / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot(spec, out, x, y, summary)
    return summary


def plot(spec, out, x, y, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    names = list(spec["parameters"])
    for q, values in y.items():
        ok = np.isfinite(values)
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.hist(values[ok], bins=max(5, int(np.sqrt(ok.sum()))))
        ax.set_xlabel(q)
        ax.set_ylabel("samples")
        ax.set_title(f"{spec['name']}: {q}")
        fig.tight_layout()
        fig.savefig(pathlib.Path(out) / f"histogram_{q}.png", dpi=100)
        plt.close(fig)
        fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.2), squeeze=False)
        for i, n in enumerate(names):
            axes[0][i].scatter(x[ok, i], values[ok], s=6)
            axes[0][i].set_xlabel(n)
            axes[0][i].ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
        axes[0][0].set_ylabel(q)
        fig.tight_layout()
        fig.savefig(pathlib.Path(out) / f"scatter_{q}.png", dpi=100)
        plt.close(fig)
        morris = summary["quantities"][q].get("morris")
        if morris:
            fig, ax = plt.subplots(figsize=(1.2 * len(names) + 2, 4))
            at = np.arange(len(names))
            ax.bar(at, [morris[n]["mu_star"] for n in names], 0.6,
                   yerr=[morris[n]["mu_star_conf"] for n in names], label="mu* (mean |elementary effect|)")
            ax.plot(at, [morris[n]["sigma"] for n in names], "ko", label="sigma (non-linearity, interaction)")
            ax.set_xticks(at, names)
            ax.set_ylabel(f"Morris index of {q} (95 % confidence)")
            ax.set_title(f"{spec['name']}: {q}")
            ax.legend()
            fig.tight_layout()
            fig.savefig(pathlib.Path(out) / f"morris_{q}.png", dpi=100)
            plt.close(fig)
        indices = summary["quantities"][q].get("sobol")
        if indices:
            fig, ax = plt.subplots(figsize=(1.2 * len(names) + 2, 4))
            at = np.arange(len(names))
            ax.bar(at - 0.2, [indices[n]["S1"] for n in names], 0.4,
                   yerr=[indices[n]["S1_conf"] for n in names], label="first order S1")
            ax.bar(at + 0.2, [indices[n]["ST"] for n in names], 0.4,
                   yerr=[indices[n]["ST_conf"] for n in names], label="total ST")
            ax.set_xticks(at, names)
            ax.set_ylabel("Sobol index (95 % confidence)")
            ax.set_title(f"{spec['name']}: {q}")
            ax.legend()
            fig.tight_layout()
            fig.savefig(pathlib.Path(out) / f"sobol_{q}.png", dpi=100)
            plt.close(fig)


def connect(address):
    """A client of the Dask scheduler at `address`, or a SpecError that names it: an
    address Dask cannot read (no port), or a scheduler that does not answer within
    Dask's connect timeout (30 s by default, `distributed.comm.timeouts.connect`)."""
    from distributed import Client
    from distributed.comm.addressing import parse_address, parse_host_port
    try:
        scheme, location = parse_address(address, strict=False)
        if scheme in ("tcp", "tls"):
            parse_host_port(location)
    except ValueError as e:
        raise SpecError(f"--scheduler {address!r} is not a Dask address tcp://HOST:PORT ({e})") from None
    try:
        return Client(address)
    except OSError as e:
        raise SpecError(f"--scheduler {address}: no Dask scheduler answered ({e})") from None


def main(argv=None):
    p = cli_args.ArgumentParser(prog="scripts/study", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", type=pathlib.Path, help="the study (TOML or YAML)")
    p.add_argument("--out", type=pathlib.Path, help="results folder (default out/study-NAME)")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--workers", type=cli_args.whole_number(0), default=os.cpu_count(),
                   help="workers of the local cluster (default: all cores); 0 runs the samples here, serially")
    p.add_argument("--limit", type=cli_args.whole_number(0),
                   help="compute at most this many of the missing samples (0: only summarise)")
    p.add_argument("--retry-failed", action="store_true", help="compute the failed samples again")
    args = p.parse_args(argv)
    try:
        spec = read_spec(args.spec)
    except SpecError as e:
        raise SystemExit(f"study: error: {e}")
    out = args.out or ROOT / "out" / f"study-{spec['name'].replace(' ', '_')}"
    try:  # every table before the first study starts, not the second after the first
        for sub_spec, _ in study_per_table(spec, out):
            check_table(sub_spec["table"])
    except SpecError as e:
        raise SystemExit(f"study: error: {e}")
    client = cluster = None
    try:
        if args.scheduler:
            client = connect(args.scheduler)
        elif args.workers > 0:
            from distributed import Client, LocalCluster
            cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster)
        if client is not None:
            print(f"study: Dask dashboard {client.dashboard_link}", file=sys.stderr)
        started = time.perf_counter()  # the study, not the cluster's start-up
        computed = {}
        for sub_spec, folder in study_per_table(spec, out):
            computed[folder] = run_study(sub_spec, folder, client=client, limit=args.limit,
                                         retry_failed=args.retry_failed)
        wall = time.perf_counter() - started
    except SpecError as e:
        raise SystemExit(f"study: error: {e}")
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    total = sum(computed.values())
    print(f"study: {total} samples computed in {wall:.1f} s ({total / wall if wall else 0:.1f} per s)")
    for sub_spec, folder in study_per_table(spec, out):
        summary = summarise(sub_spec, folder)
        print(f"study: {summary['finished']} of {summary['samples']} finished, {len(summary['failed'])} failed "
              f"on {pathlib.Path(sub_spec['table']).name} -> {folder}")
        for q, entry in summary["quantities"].items():
            if "mean" in entry:
                print(f"study: {q}: mean {entry['mean']:.4g}, std {entry['std']:.3g}, "
                      f"5-95 % [{entry['quantiles']['0.05']:.4g}, {entry['quantiles']['0.95']:.4g}]")
            for n, s in entry.get("sobol", {}).items():
                print(f"study:   {n}: S1 {s['S1']:.3f} ± {s['S1_conf']:.3f}, ST {s['ST']:.3f} ± {s['ST_conf']:.3f}")


if __name__ == "__main__":
    cli_args.run(main)
