"""Plot a bifurcation diagram written by `bogie bifurcation`."""

import csv
import sys


def main():
    data, png, v_c, v_h, v_s, table = sys.argv[1], sys.argv[2], *map(float, sys.argv[3:6]), sys.argv[6]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(data)))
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
        ax.axvline(speed, color=colour, linestyle="--", linewidth=1)
        ax.text(speed, ax.get_ylim()[1] * 0.95, f" {name} = {speed:.2f}", color=colour, rotation=90, va="top")
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("settled amplitude / offset of the front wheelset [mm]")
    ax.set_title(f"Cooperrider bogie: bifurcation diagram ({table.split('/')[-1]})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="center left")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main()
