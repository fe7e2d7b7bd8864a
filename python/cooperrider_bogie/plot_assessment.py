"""Plot the table written by `bogie assess --out` (which calls this script for its --plot):
each case's three limited running-safety figures as fractions of their limits (Y/Q and
Σ Y as 2 m means, the 100 m rms of Σ Y), a bar above 1 exceeding its limit."""

import csv

from . import cli_args
from . import preflight


FIGURES = (
    ("Y_over_Q_2m", "Y/Q (2 m mean)"),
    ("sum_Y_2m_kN", "Σ Y (2 m mean)"),
    ("sum_Y_rms_100m_kN", "rms of Σ Y (100 m)"),
)


def read_rows(path):
    """The CSV's rows, checked for the columns the plot reads; SystemExit naming the file
    and what is wrong (it is not `bogie assess`'s, or cannot be read)."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError) as e:
        raise cli_args.refused(f"plot-assessment: error: {path}: cannot be read ({e})")
    columns = ["case", "ending"] + [c + s for c, _ in FIGURES for s in ("", "_limit")]
    missing = [c for c in columns if not rows or c not in rows[0]]
    if missing:
        raise cli_args.refused(f"plot-assessment: error: {path}: no rows with the columns {', '.join(missing)} "
                               "(a CSV of bogie assess --out)")
    for line, row in enumerate(rows, start=2):
        for c, _ in FIGURES:
            for name in (c, c + "_limit"):
                if row[name] == "":
                    continue
                try:
                    float(row[name])
                except ValueError:
                    raise cli_args.refused(f"plot-assessment: error: {path}: line {line}: {name} {row[name]!r} is no number")
    return rows


def fractions(row):
    """Each limited figure of a case over its limit; None where the run was too short."""
    return [float(row[c]) / float(row[c + "_limit"]) if row[c] != "" else None for c, _ in FIGURES]


def main():
    p = cli_args.ArgumentParser(prog="scripts/plot-assessment", description=__doc__)
    p.add_argument("data", help="the CSV of bogie assess --out")
    p.add_argument("png", help="the plot to write")
    p.add_argument("table", help="the contact table's name, for the title")
    args = p.parse_args()
    try:
        preflight.writable(args.png)
    except preflight.PreflightError as e:
        raise cli_args.refused(f"plot-assessment: error: {e}")
    rows = read_rows(args.data)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    height = 0.8 / len(FIGURES)
    fig, ax = plt.subplots(figsize=(10, 1.2 + 0.55 * len(rows)))
    colours = ("tab:blue", "tab:orange", "tab:green")
    for k, row in enumerate(rows):
        for j, (value, (_, label), colour) in enumerate(zip(fractions(row), FIGURES, colours)):
            y = k + (j - 1) * height
            if value is None:
                ax.text(0.01, y, "run too short", va="center", fontsize=7, color=colour)
                continue
            ax.barh(y, value, height=height, color=colour, edgecolor="red" if value > 1 else colour,
                    linewidth=2 if value > 1 else 0, label=label if k == 0 else None)
        if row["ending"] == "left_table":
            ax.text(1.02, k, "a wheel left the table", va="center", fontsize=8, color="red",
                    transform=ax.get_yaxis_transform())
    ax.axvline(1.0, color="red", linestyle="--", linewidth=1, label="limit")
    ax.set_yticks(range(len(rows)), [r["case"] for r in rows], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("figure / its limit (EN 14363-style: 0.8, Prud'homme's α (10 kN + 2 Q0/3), half of it)")
    ax.set_title(f"Cooperrider bogie: running safety of the track cases ({args.table.split('/')[-1]})")
    ax.grid(True, axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)


def command():
    """`scripts/plot-assessment`: `main` with the scripts' handling of a closed pipe and of Ctrl-C."""
    cli_args.run(main, "plot-assessment")


if __name__ == "__main__":
    command()
