"""One sample of a study, as a Dask worker runs it: the client's files written to this
machine once, `bogie stability` or the FMU run, the quantities measured. Failures are
results too.

The client registers this module to be pickled by value (`run.run_study`): a worker gets
these functions from the client and needs no copy of the project, only Python with the
study's libraries. So this module imports nothing of the project's at run time but the
constants it was given (`QUANTITIES`)."""

import json
import os
import pathlib
import subprocess
import tempfile
import time

import numpy as np
from fmpy import simulate_fmu

from .spec import QUANTITIES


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
    # The command ends with this worker (bogie's BOGIE_PARENT_PID): a worker killed or
    # a study interrupted leaves no `bogie` running on to its sample's end.
    environment = {**os.environ, "BOGIE_PARENT_PID": str(os.getpid())}
    try:
        run = subprocess.run([binary, *args], capture_output=True, text=True, timeout=timeout,
                             env=environment)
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


def run_sample(payload, sample, names, row, quantities, speed, duration, timeout):
    """One task: the quantities at one parameter set. Failures are results too."""
    started = time.perf_counter()
    values = dict(zip(names, (float(v) for v in row)))
    out = {"sample": sample, **values, "bounds": "", "error": ""}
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
        # Not a failure, but no figure either: v_S lies above the search's top.
        if "v_S" in quantities and report.get("v_S_above") is not None:
            out["bounds"] = (f"v_S > {report['v_S_above']:g} m/s (the settled cycle is symmetric "
                             "at every speed of the search)")
        out["error"] = "; ".join(failed)
    except Exception as e:  # recorded with the sample, never stops the study
        out["error"] = str(e).replace("\n", " ")
        for q in quantities:
            out[q] = None
    out["seconds"] = time.perf_counter() - started
    return out
