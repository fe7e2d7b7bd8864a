"""Work-precision study of the engine's DOPRI5 (issue 11): for each table (the
project's and, when ../shared/ is there, the reference) and speed (135 and 40 m/s),
`bogie simulate` 25 s at rtol = atol = 1e-4 ... 1e-8 against a converged run at 1e-11,
reporting the right-hand-side evaluations (deterministic), the largest deviation of the
three lateral displacements over the first 2 s, and the settled cycle's amplitude,
offset and frequency over 20-25 s (front wheelset). With --diffsol it also runs the
diffsol comparison (examples/work_precision.rs, built with --features diffsol-study).
Prints Markdown tables."""

import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
REFERENCE = ROOT.parent / "shared" / "data" / "reference" / "RSGEO_DTU_S1002_UIC60_1in40.dat"
TOLERANCES = ["1e-8", "1e-7", "1e-6", "1e-5", "1e-4"]


def simulate(table, speed, tol, out):
    run = subprocess.run([str(ROOT / "target" / "release" / "bogie"), "simulate", "--table", str(table),
                          "--speed", str(speed), "--rtol", tol, "--atol", tol, "--out", str(out)],
                         capture_output=True, text=True, check=True)
    last = run.stderr.strip().splitlines()[-1]
    return int(last.split(",")[-1].split()[0])  # "... N right-hand-side evaluations"


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["time"]) for r in rows])
    y = np.array([[float(r[k]) for k in ("front.y", "rear.y", "frame.y")] for r in rows])
    return t, y


def cycle(t, y):
    late = t >= 20.0 - 1e-9
    front, times = y[late, 0], t[late]
    amplitude, offset = 0.5 * (front.max() - front.min()), 0.5 * (front.max() + front.min())
    up = [times[i] + (offset - front[i]) * (times[i + 1] - times[i]) / (front[i + 1] - front[i])
          for i in range(len(front) - 1) if front[i] < offset <= front[i + 1]]
    frequency = (len(up) - 1) / (up[-1] - up[0]) if len(up) > 2 else float("nan")
    return amplitude, offset, frequency


def study(table, name, speed, folder):
    truth_path = folder / f"{name}_{speed}_1e-11.csv"
    simulate(table, speed, "1e-11", truth_path)
    t0, y0 = load(truth_path)
    a0, o0, f0 = cycle(t0, y0)
    decaying = a0 < 1e-6
    print(f"\n**{name} table, {speed} m/s** (converged: DOPRI5 at 1e-11"
          + (f"; cycle {a0 * 1e3:.4f} mm, offset {o0 * 1e3:.4f} mm, {f0:.4f} Hz)" if not decaying else "; the motion decays)"))
    print("\n| rtol = atol | evaluations (25 s) | deviation, first 2 s [m] |"
          + ("" if decaying else " amplitude error [m] | offset error [m] | frequency error [Hz] |"))
    print("|---|---|---|" + ("" if decaying else "---|---|---|"))
    for tol in TOLERANCES:
        path = folder / f"{name}_{speed}_{tol}.csv"
        evaluations = simulate(table, speed, tol, path)
        t, y = load(path)
        n = min(int((t <= 2.0 + 1e-9).sum()), int((t0 <= 2.0 + 1e-9).sum()))
        deviation = np.abs(y[:n] - y0[:n]).max()
        row = f"| {tol} | {evaluations:,} | {deviation:.1e} |"
        if not decaying:
            a, o, f = cycle(t, y)
            row += f" {abs(a - a0):.1e} | {abs(o - o0):.1e} | {abs(f - f0):.1e} |"
        print(row.replace(",", " "))


def main(argv=None):
    p = argparse.ArgumentParser(prog="scripts/work-precision", description=__doc__)
    p.add_argument("--diffsol", action="store_true", help="also run examples/work_precision (diffsol's methods)")
    args = p.parse_args(argv)
    tables = [(ROOT / "resources" / "rsgeo.dat", "project")]
    if REFERENCE.is_file():
        tables.insert(0, (REFERENCE, "reference"))
    else:
        print(f"work-precision: {REFERENCE} is absent: the reference table is not run", file=sys.stderr)
    with tempfile.TemporaryDirectory() as tmp:
        for table, name in tables:
            for speed in (135, 40):
                study(table, name, speed, pathlib.Path(tmp))
    if args.diffsol:
        for table, name in tables:
            for speed in (135, 40):
                run = subprocess.run(["cargo", "run", "--quiet", "--release", "--features", "diffsol-study",
                                      "--example", "work_precision", "--", str(table), str(speed)],
                                     cwd=ROOT, capture_output=True, text=True, check=True)
                print(f"\n```\n# {name} table\n{run.stdout.strip()}\n```")


if __name__ == "__main__":
    main()
