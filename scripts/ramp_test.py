"""The quick ramp estimate of the critical speed v_C through the FMU: the speed input is
held, then lowered at a constant rate, with FMPy as the master; the estimate is the
speed at which the hunting collapses. Compared with the engine's own ramp estimate
(`bogie stability --json`, field v_C_ramp, same settings)."""

import argparse
import json
import pathlib
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
WINDOW = 0.5  # s, as the engine's ramp estimate


def fmu_ramp(fmu, speed=135.0, hold=15.0, deceleration=3.0, table=None, interval=0.005):
    """(estimate [m/s], result) from a simulation of the FMU with a ramped speed input."""
    from fmpy import simulate_fmu
    t_end = hold + 0.98 * speed / deceleration
    signal = np.array([(0.0, speed), (hold, speed), (t_end, speed - deceleration * (t_end - hold))],
                      dtype=[("time", float), ("V", float)])
    start = {"contact_table": str(table)} if table else {}
    result = simulate_fmu(str(fmu), stop_time=t_end, output_interval=interval, input=signal,
                          start_values=start, output=["front.y", "rear.y", "frame.y", "V_actual"])
    t, y = result["time"], result["front.y"]
    hunting = np.abs(y[(t >= hold - WINDOW) & (t <= hold)]).max()
    for k in np.nonzero(t >= hold + WINDOW)[0]:
        recent = np.abs(y[(t >= t[k] - WINDOW) & (t <= t[k])]).max()
        if recent < 0.1 * hunting:
            return speed - deceleration * (t[k] - hold), result
    raise RuntimeError("the hunting did not collapse during the ramp")


def engine_ramp(table=None):
    cmd = [str(ROOT / "target" / "release" / "bogie"), "stability", "--json"]
    if table:
        cmd += ["--table", str(table)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)["v_C_ramp"]


def main():
    p = argparse.ArgumentParser(prog="scripts/ramp-test", description=__doc__)
    p.add_argument("--fmu", type=pathlib.Path, default=ROOT / "dist" / "CooperriderBogie.fmu")
    p.add_argument("--table", type=pathlib.Path, help="contact table (the FMU's contact_table)")
    p.add_argument("--plot", type=pathlib.Path, default=ROOT / "out" / "ramp-test.png")
    args = p.parse_args()
    estimate, r = fmu_ramp(args.fmu, table=args.table)
    engine = engine_ramp(args.table)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 7))
    for name, label in [("front.y", "front wheelset"), ("rear.y", "rear wheelset"), ("frame.y", "frame")]:
        a.plot(r["time"], r[name] * 1e3, linewidth=0.6, label=label)
        b.plot(r["V_actual"], r[name] * 1e3, linewidth=0.6, label=label)
    a.set_xlabel("time [s]")
    b.set_xlabel("speed V [m/s]")
    b.invert_xaxis()
    for ax in (a, b):
        ax.set_ylabel("lateral displacement [mm]")
        ax.grid(True, alpha=0.3)
    b.axvline(estimate, color="k", linestyle="--", linewidth=1)
    b.text(estimate, b.get_ylim()[1] * 0.9, f" ramp estimate {estimate:.2f} m/s")
    a.legend()
    a.set_title("Speed held at 135 m/s for 15 s, then lowered at 3 m/s² (FMU driven by FMPy)")
    fig.tight_layout()
    args.plot.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.plot, dpi=110)
    print(f"ramp-test: FMU ramp estimate of v_C {estimate:.3f} m/s; engine {engine:.3f} m/s; "
          f"difference {estimate - engine:+.3f} m/s; plot {args.plot}")
    if abs(estimate - engine) > 0.5:
        print("ramp-test: error: the FMU and the engine disagree by more than 0.5 m/s", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
