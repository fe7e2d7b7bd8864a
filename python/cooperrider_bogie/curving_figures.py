"""The bogie's quasi-static curving state, and v_H, v_C and the ramp's v_C about it,
against the curve's radius: `bogie curving` and `bogie stability` for each radius, once
with the cant that balances the speed (at most 0.2 rad) and once with 110 mm of cant
(0.0733 rad over the 1.5 m between the rails), and the straight track's analysis for
comparison; a Markdown table on standard output and a plot. `--linear-only` leaves out
v_C (seconds instead of a minute). `--wagon` runs `bogie vehicle stability` on the same
cases instead: the wagon's v_H and each bogie's v_C about the wagon's curving state."""

import csv
import json
import pathlib
import subprocess
import sys
import tempfile

from . import cli_args
from . import engine_cli
from . import preflight

RADII = [3000.0, 1600.0, 1000.0, 600.0]
CANT_110_MM = 0.0733
G = 9.81


def balanced(speed, radius):
    return min(0.2, speed * speed / (G * radius))


def run(args, bogie=engine_cli.BOGIE):
    """The command's standard output, or the reason it failed."""
    done = subprocess.run([str(bogie), *args], capture_output=True, text=True)
    if done.returncode != 0:
        return None, engine_cli.error_line(done.stderr).removeprefix(engine_cli.ERROR)
    return done.stdout, None


def curving_row(table, speed, radius, cant, folder, bogie=engine_cli.BOGIE):
    """The curving state's quantities by name, or the reason there is none."""
    out = pathlib.Path(folder) / "curving.csv"
    _, error = run(["curving", "--table", str(table), "--speed", str(speed), "--curve-radius",
                    str(radius), "--cant", str(cant), "--out", str(out)], bogie)
    if error:
        return None, error
    with open(out, newline="") as f:
        row = next(csv.DictReader(f))
    return {k: float(v) for k, v in row.items()}, None


def speeds(table, radius, cant, linear_only, bogie=engine_cli.BOGIE):
    """`bogie stability --json` about the curving state (radius None: the straight):
    {"v_H": (speed, frequency) or None, "v_C": bracket's middle or None, "v_C_ramp",
    "why_not": {quantity: reason}}; an analysis that is incomplete (exit status 1) still
    gives its JSON, a refused one (2) only its reason, under "v_H"."""
    args = ["stability", "--json", "--table", str(table)]
    if radius is not None:
        args += ["--curve-radius", str(radius), "--cant", str(cant)]
    if linear_only:
        args.append("--linear-only")
    done = subprocess.run([str(bogie), *args], capture_output=True, text=True)
    if not done.stdout.strip():
        why = engine_cli.error_line(done.stderr).removeprefix(engine_cli.ERROR)
        return {"v_H": None, "v_C": None, "v_C_ramp": None, "why_not": {"v_H": why}}
    found = json.loads(done.stdout)
    v_c = found.get("v_C")
    return {
        "v_H": (found["v_H"], found["hunting_frequency_hz"]) if found["v_H"] is not None else None,
        "v_C": sum(v_c) / 2 if v_c else None,
        "v_C_ramp": found.get("v_C_ramp"),
        "why_not": found.get("errors", {}),
    }


# How much of a reason the wagon's table shows.
WAGON_REASON = 160


def wagon_speeds(table, radius, cant, bogie=engine_cli.BOGIE):
    """`bogie vehicle stability --json` about the wagon's curving state (radius None: the
    straight): {"v_H", "bogie_v_H": speed or None, "v_C_leading", "v_C_trailing":
    (bracket's middle, amplitude at its top [m]) or None, "why_not": {quantity:
    reason}}; a refused analysis (exit status 2) gives only its reason, under "v_H"."""
    args = ["vehicle", "stability", "--json", "--table", str(table)]
    if radius is not None:
        args += ["--curve-radius", str(radius), "--cant", str(cant)]
    done = subprocess.run([str(bogie), *args], capture_output=True, text=True)
    if not done.stdout.strip():
        why = engine_cli.error_line(done.stderr).removeprefix(engine_cli.ERROR)
        return {"v_H": None, "bogie_v_H": None, "v_C_leading": None, "v_C_trailing": None,
                "why_not": {"v_H": why}}
    found = json.loads(done.stdout)
    row, why_not = {}, {}
    for name in ("v_H", "bogie_v_H"):
        value = found[name]
        row[name] = value if isinstance(value, (int, float)) else None
        if row[name] is None:
            why_not[name] = value["error"].removeprefix("wagon: ").removeprefix("single bogie: ")
    for position in ("leading", "trailing"):
        v_c = found[f"v_C_{position}"]
        name = f"v_C_{position}"
        if "error" in v_c:
            row[name] = None
            why_not[name] = v_c["error"].removeprefix(f"the wagon's v_C at the {position} bogie: ")
        else:
            row[name] = (sum(v_c["bracket"]) / 2, v_c["amplitude_at_high_m"])
    return {**row, "why_not": why_not}


def wagon_cases(table, speed, progress):
    progress("the wagon on the straight track")
    rows = [{"radius": None, "cant_label": "straight", "cant": 0.0,
             **wagon_speeds(table, None, 0.0)}]
    for radius in RADII:
        for label, cant in (("balanced", balanced(speed, radius)), ("110 mm", CANT_110_MM)):
            progress(f"the wagon, R = {radius:.0f} m, {label} cant")
            rows.append({"radius": radius, "cant_label": label, "cant": cant,
                         **wagon_speeds(table, radius, cant)})
    return rows


def wagon_markdown(rows, speed, table_name):
    def v_c(r, name):
        value = r.get(name)
        if value is None:
            return figure(r, name, width=WAGON_REASON)
        middle, amplitude = value
        return f"{middle:.2f} ({amplitude * 1e3:.2f} mm)"

    lines = [
        f"The wagon's v_H and each bogie's v_C (the front wheelset's amplitude at the "
        f"bracket's top) about the wagon's curving state, the cant balancing {speed:g} m/s "
        f"or 110 mm, table {table_name}:",
        "",
        "| R [m] | cant [rad] | wagon v_H [m/s] | bogie alone v_H [m/s] | v_C leading [m/s] "
        "| v_C trailing [m/s] |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        where = "straight | 0" if r["radius"] is None else \
            f"{r['radius']:.0f} | {r['cant']:.4f} ({r['cant_label']})"
        lines.append(f"| {where} | {figure(r, 'v_H', width=WAGON_REASON)} "
                     f"| {figure(r, 'bogie_v_H', width=WAGON_REASON)} "
                     f"| {v_c(r, 'v_C_leading')} | {v_c(r, 'v_C_trailing')} |")
    return "\n".join(lines)


def cases(table, speed, folder, progress, linear_only=False):
    progress("the straight track")
    rows = [{"radius": None, "cant_label": "straight", "cant": 0.0, "state": None, "why": None,
             **speeds(table, None, 0.0, linear_only)}]
    for radius in RADII:
        for label, cant in (("balanced", balanced(speed, radius)), ("110 mm", CANT_110_MM)):
            progress(f"R = {radius:.0f} m, {label} cant")
            state, why = curving_row(table, speed, radius, cant, folder)
            rows.append({"radius": radius, "cant_label": label, "cant": cant, "state": state,
                         "why": why, **speeds(table, radius, cant, linear_only)})
    return rows


def figure(r, name, digits=2, width=60):
    """A speed of the row, or why it has none (the first `width` characters)."""
    value = r.get(name)
    if value is not None:
        return f"{value:.{digits}f}"
    why = r["why_not"].get(name)
    return f"none: {why[:width]}" if why else "—"


def markdown(rows, speed, table_name):
    lines = [
        f"Quasi-static curving at {speed:g} m/s, and v_H, v_C and the ramp's v_C about the "
        f"curving state, table {table_name}:",
        "",
        "| R [m] | cant [rad] | front y [mm] | rear y [mm] | front ψ [mrad] | rear ψ [mrad] "
        "| outer Y front [kN] | Q outer/inner front [kN] | max Y/Q | v_H [m/s] (f [Hz]) "
        "| v_C [m/s] | ramp v_C [m/s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        s = r["state"]
        hopf = f"{r['v_H'][0]:.2f} ({r['v_H'][1]:.2f})" if r["v_H"] else figure(r, "v_H")
        tail = f"{hopf} | {figure(r, 'v_C')} | {figure(r, 'v_C_ramp')} |"
        if r["radius"] is None:
            lines.append(f"| straight | 0 | centred | | | | | | | {tail}")
            continue
        if s is None:
            lines.append(f"| {r['radius']:.0f} | {r['cant']:.4f} ({r['cant_label']}) | "
                         f"none: {r['why'][:80]} | | | | | | | {tail}")
            continue
        outer = "right" if r["radius"] > 0 else "left"
        inner = "left" if outer == "right" else "right"
        quotients = [abs(s[f"{w}.{side}.Y_over_Q"]) for w in ("front", "rear") for side in ("left", "right")]
        lines.append(
            f"| {r['radius']:.0f} | {r['cant']:.4f} ({r['cant_label']}) "
            f"| {s['front.y'] * 1e3:.3f} | {s['rear.y'] * 1e3:.3f} "
            f"| {s['front.psi'] * 1e3:.3f} | {s['rear.psi'] * 1e3:.3f} "
            f"| {s[f'front.{outer}.Y'] * 1e-3:.2f} "
            f"| {s[f'front.{outer}.Q'] * 1e-3:.1f} / {s[f'front.{inner}.Q'] * 1e-3:.1f} "
            f"| {max(quotients):.3f} | {tail}")
    return "\n".join(lines)


def plot(rows, speed, table_name, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (offset, hopf) = plt.subplots(1, 2, figsize=(11, 4.2))
    straight = [r for r in rows if r["radius"] is None]
    for label, marker, colour in (("balanced", "o", "tab:blue"), ("110 mm", "s", "tab:red")):
        chosen = [r for r in rows if r["cant_label"] == label]
        curvature = [1e3 / r["radius"] for r in chosen]
        for name, style in (("front.y", "-"), ("rear.y", "--")):
            offset.plot(curvature, [r["state"][name] * 1e3 if r["state"] else float("nan") for r in chosen],
                        style, marker=marker, label=f"{name}, {label} cant")
        # The speeds start at the straight track's (curvature 0).
        with_straight = straight + chosen
        at = [0.0] + curvature if straight else curvature
        hopf.plot(at, [r["v_H"][0] if r["v_H"] else float("nan") for r in with_straight],
                  "-", marker=marker, color=colour, label=f"v_H, {label} cant")
        if any(r.get("v_C") is not None for r in with_straight):
            hopf.plot(at, [r["v_C"] if r.get("v_C") is not None else float("nan") for r in with_straight],
                      ":", marker=marker, color=colour, markerfacecolor="none", label=f"v_C, {label} cant")
    offset.set_xlabel("curvature 1000/R [1/km]")
    offset.set_ylabel("lateral offset [mm]")
    offset.set_title(f"quasi-static curving at {speed:g} m/s")
    hopf.set_xlabel("curvature 1000/R [1/km]")
    hopf.set_ylabel("speed [m/s]")
    hopf.set_title("v_H and v_C about the curving state")
    for ax in (offset, hopf):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"table {table_name}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=90)


def main():
    p = cli_args.ArgumentParser(prog="scripts/curving-figures", description=__doc__)
    p.add_argument("--table", default=str(engine_cli.ROOT / "resources" / "rsgeo.dat"))
    p.add_argument("--speed", type=float, default=30.0)
    p.add_argument("--plot", help="PNG file")
    p.add_argument("--linear-only", action="store_true", help="v_H alone, without v_C and the ramp")
    p.add_argument("--wagon", action="store_true",
                   help="the whole wagon's v_H and v_C at each bogie (`bogie vehicle stability`)")
    args = p.parse_args()
    if args.wagon and (args.plot or args.linear_only):
        raise cli_args.refused("curving-figures: error: --wagon takes neither --plot nor --linear-only")
    fault = engine_cli.table_fault(args.table)
    if fault:
        raise cli_args.refused(f"curving-figures: error: {fault}")
    if args.plot:
        try:
            preflight.writable(args.plot)
        except preflight.PreflightError as e:
            raise cli_args.refused(f"curving-figures: error: {e}")
    name = pathlib.Path(args.table).name
    progress = lambda what: print(f"curving-figures: {what}", file=sys.stderr, flush=True)  # noqa: E731
    if args.wagon:
        print(wagon_markdown(wagon_cases(args.table, args.speed, progress), args.speed, name))
        return
    with tempfile.TemporaryDirectory() as folder:
        rows = cases(args.table, args.speed, folder, progress, args.linear_only)
    print(markdown(rows, args.speed, name))
    if args.plot:
        plot(rows, args.speed, name, args.plot)
        print(f"curving-figures: wrote {args.plot}", file=sys.stderr)


def command():
    """`scripts/curving-figures`: `main` with the scripts' handling of a closed pipe and of Ctrl-C."""
    cli_args.run(main, "curving-figures")


if __name__ == "__main__":
    command()
