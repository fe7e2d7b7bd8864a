"""Plot a bifurcation diagram written by `bogie bifurcation` (which calls this script for
its --plot): the settled amplitudes and offsets of the front wheelset on both sweeps,
with the analysis' v_C, v_H and v_S marked (on a curve, without v_S)."""

import csv
import math

from . import cli_args
from . import preflight


COLUMNS = ("speed", "sweep", "derailed", "front_amplitude", "front_offset")


def read_rows(path):
    """The CSV's rows, checked for the columns the plot reads; SystemExit naming the
    file and what is wrong (it is not `bogie bifurcation`'s, or cannot be read)."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError) as e:
        raise cli_args.refused(f"plot-bifurcation: error: {path}: cannot be read ({e})")
    missing = [c for c in COLUMNS if not rows or c not in rows[0]]
    if missing:
        raise cli_args.refused(f"plot-bifurcation: error: {path}: no rows with the columns {', '.join(missing)} "
                         "(a CSV of bogie bifurcation --out)")
    for line, row in enumerate(rows, start=2):
        for c in ("speed", "front_amplitude", "front_offset"):
            try:
                float(row[c])
            except (TypeError, ValueError):
                raise cli_args.refused(f"plot-bifurcation: error: {path}: line {line}: {c} {row[c]!r} is no number")
    return rows


def main():
    p = cli_args.ArgumentParser(prog="scripts/plot-bifurcation", description=__doc__)
    p.add_argument("data", help="the CSV of bogie bifurcation --out")
    p.add_argument("png", help="the plot to write")
    for name, symbol in (("v_c", "v_C"), ("v_h", "v_H"), ("v_s", "v_S")):
        p.add_argument(name, type=float, help=f"{symbol} [m/s], marked (nan: none, as v_S on a curve)")
    p.add_argument("table", help="the contact table's name, for the title")
    args = p.parse_args()
    data, png, v_c, v_h, v_s, table = args.data, args.png, args.v_c, args.v_h, args.v_s, args.table
    try:
        preflight.writable(png)
    except preflight.PreflightError as e:
        raise cli_args.refused(f"plot-bifurcation: error: {e}")
    rows = read_rows(data)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(10, 5.5))
    for sweep, marker, label in [("up", "o", "up-sweep (from the stable state)"),
                                 ("down", "x", "down-sweep (from the hunting state)")]:
        r = [x for x in rows if x["sweep"] == sweep and x["derailed"] == "false"]
        v = [float(x["speed"]) for x in r]
        ax.plot(v, [float(x["front_amplitude"]) * 1e3 for x in r], marker, markersize=4, label=f"front wheelset, {label}")
        ax.plot(v, [float(x["front_offset"]) * 1e3 for x in r], marker, markersize=2, alpha=0.5,
                label=f"front offset, {sweep}")
    derailed = sorted({float(x["speed"]) for x in rows if x["derailed"] == "true"})
    if derailed:
        ax.axvspan(derailed[0], derailed[-1], color="grey", alpha=0.15, label="a wheel leaves the table")
    for speed, name, colour in [(v_c, "v_C", "tab:green"), (v_h, "v_H", "tab:red"), (v_s, "v_S", "tab:purple")]:
        if math.isnan(speed):
            continue
        ax.axvline(speed, color=colour, linestyle="--", linewidth=1)
        ax.text(speed, ax.get_ylim()[1] * 0.95, f" {name} = {speed:.2f}", color=colour, rotation=90, va="top")
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("settled amplitude / offset of the front wheelset [mm]")
    ax.set_title(f"Cooperrider bogie: bifurcation diagram ({table.split('/')[-1]})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center left")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def command():
    """`scripts/plot-bifurcation`: `main` with the scripts' handling of a closed pipe and of Ctrl-C."""
    cli_args.run(main, "plot-bifurcation")


if __name__ == "__main__":
    command()
