#!/usr/bin/env python3
"""Build dist/CooperriderBogie.fmu, dist/CarBody.fmu and dist/vehicle.ssp (FMI 2.0), and
the same three of FMI 3.0 in dist/fmi3/: one release build of the FMI library, which
exports both standards' functions, packaged for each FMU with its model description and
generated documentation; the bogie's also with the contact table in resources/. The one
binary serves both FMUs: fmi2Instantiate (fmi3InstantiateCoSimulation) picks the model by
its GUID (instantiation token). vehicle.ssp (SSP 1.0) is the wagon:
ssp/SystemStructure.ssd with the two FMUs in resources/. The FMI 3.0 model descriptions
are generated from the FMI 2.0 ones (fmi3_description), the one source of both.

The archives are reproducible: entries in a fixed order, fixed timestamps and
permissions, so the same sources give the same bytes.

Each FMU carries the machine's own binary (binaries/linux64, FMI 3.0's x86_64-linux;
darwin64 on a Mac) and, cross-built on Linux (platforms.py), the Windows one (win64,
x86_64-windows); the FMI 3.0 FMUs also the aarch64 Linux one (aarch64-linux), for which
FMI 2.0 has no folder. Where a cross build's tools are missing and cannot be installed,
the FMUs carry the others and the build says which platform it left out and why.

usage: scripts/build-fmu [--table FILE] [--out FILE.fmu] [--car-body-out FILE.fmu]
                        [--ssp-out FILE.ssp] [--fmi3-out DIR] [--platforms LIST]

--table FILE         the RSGEO contact table to ship as resources/rsgeo.dat
                     (default: the project's own resources/rsgeo.dat)
--out FILE           the bogie FMU (default dist/CooperriderBogie.fmu)
--car-body-out FILE  the car-body FMU (default: CarBody.fmu beside the bogie's)
--ssp-out FILE       the wagon's SSP (default: vehicle.ssp beside the bogie's FMU)
--fmi3-out DIR       the folder of the FMI 3.0 FMUs and SSP, named as the FMI 2.0 ones
                     (default: fmi3/ beside the bogie's FMU)
--platforms LIST     the binaries to carry: the machine's own (linux64 or darwin64), win64
                     and aarch64-linux (default: all, leaving out a cross build with a
                     warning where it cannot be built; named here, a platform that cannot
                     be built is an error)
"""

import argparse
import html
import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

from .paths import ROOT
from . import cli_args, engine_cli
from . import platforms, preflight
from .reproducible_zip import archive
from .fmi3_description import TYPES, ConversionError, convert
IDENTIFIER = "CooperriderBogie"
CAR_BODY = "CarBody"
# One folder per FMU: its modelDescription.xml (which build.rs also reads) and
# documentation.html, the model's description in the archive's documentation/index.html.
FMUS = ROOT / "fmus"
SYSTEM_STRUCTURE = ROOT / "ssp" / "SystemStructure.ssd"


def fail(message):
    print(f"build-fmu: error: {message}", file=sys.stderr)
    sys.exit(1)


def say(message):
    print(f"build-fmu: {message}", file=sys.stderr, flush=True)


def platform_list(text):
    """The platforms of --platforms (default: this machine's and win64); this machine's
    is always built, as the command line that checks the table is."""
    own = platforms.native()
    cross = [platforms.WIN64, platforms.AARCH64_LINUX]
    if text is None:
        return [own, *cross]
    names = [n.strip() for n in text.split(",") if n.strip()]
    choices = [own.name, *(p.name for p in cross)]
    if not names or any(n not in choices for n in names):
        refuse(f"--platforms {text!r}: choose from {','.join(choices)} (this machine builds "
               f"{own.name} itself; another machine's own platform needs that machine)")
    if own.name not in names:
        refuse(f"--platforms {text!r}: {own.name} is always built (the table is checked with it)")
    return [platforms.PLATFORMS[n] for n in names]


def refuse(message):
    raise cli_args.refused(f"build-fmu: error: {message}")


def fmu_file(identifier: str, name: str) -> pathlib.Path:
    return FMUS / identifier / name


def model_text(identifier: str) -> str:
    """The model's description, an HTML fragment, from the FMU's folder."""
    return fmu_file(identifier, "documentation.html").read_text(encoding="utf-8").rstrip("\n")


def documentation(description_xml: bytes, identifier: str, title: str, model: str,
                  fmi3=False) -> bytes:
    """The FMU's documentation/index.html, from its FMI 2.0 model description; with
    `fmi3`, for the FMI 3.0 FMU (its types' FMI 3.0 names)."""
    root = ET.fromstring(description_xml)
    rows = {"input": [], "parameter": [], "output": []}
    for var in root.iter("ScalarVariable"):
        kind = next(iter(var))
        causality = var.get("causality", "local")
        cells = [
            var.get("name"),
            TYPES[kind.tag] if fmi3 else kind.tag,
            var.get("variability", "continuous"),
            kind.get("unit", ""),
            kind.get("start", ""),
            var.get("description", ""),
        ]
        rows.setdefault(causality, []).append(
            "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>"
        )
    sections = []
    for heading, key in [("Inputs", "input"), ("Parameters", "parameter"), ("Outputs", "output")]:
        sections.append(
            f"<h2>{heading}</h2>\n<table>\n<tr><th>name</th><th>type</th><th>variability</th>"
            f"<th>unit</th><th>start</th><th>description</th></tr>\n"
            + "\n".join(rows.get(key, []))
            + "\n</table>"
        )
    text = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{identifier}</title>
<style>body{{font-family:sans-serif;max-width:75em;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left}}</style></head><body>
<h1>{identifier} &mdash; {title}, FMI {"3.0" if fmi3 else "2.0"} Co-Simulation</h1>
<p>{html.escape(root.get("description", ""))}</p>
<h2>The model</h2>
{model}
{chr(10).join(sections)}
</body></html>
"""
    return text.encode("utf-8")


def package(out, identifier, libraries, description, docs, resources=(), fmi3=False):
    """Writes one FMU archive, reproducibly; `libraries` maps each Platform to its
    binary's bytes. An FMI 2.0 FMU leaves out the platforms FMI 2.0 has no folder for."""
    archive(out, [
        (f"binaries/{platform.fmi3 if fmi3 else platform.name}/{identifier}{platform.suffix}",
         library, 0o755)
        for platform, library in libraries.items() if fmi3 or platform.fmi2
    ] + [
        ("documentation/index.html", docs, 0o644),
        ("modelDescription.xml", description, 0o644),
    ] + [(f"resources/{name}", data, 0o644) for name, data in resources])


def write_archives(out, car_body_out, ssp_out, libraries, table, fmi3=False):
    """The bogie's FMU (shipping `table`), the car body's and the wagon's SSP of both;
    with `fmi3`, their FMI 3.0 versions."""
    description = fmu_file(IDENTIFIER, "modelDescription.xml").read_bytes()
    docs = documentation(description, IDENTIFIER, "Cooperrider bogie",
                         model_text(IDENTIFIER).format(table=html.escape(table.name)), fmi3)
    # A wheel that leaves the table ends the bogie's run within a step.
    package(out, IDENTIFIER, libraries, convert(description, True) if fmi3 else description,
            docs, [("rsgeo.dat", table.read_bytes())], fmi3)
    print(f"build-fmu: wrote {out} (table {table})")
    description = fmu_file(CAR_BODY, "modelDescription.xml").read_bytes()
    docs = documentation(description, CAR_BODY, "rigid car body of the wagon",
                         model_text(CAR_BODY), fmi3)
    package(car_body_out, CAR_BODY, libraries,
            convert(description, False) if fmi3 else description, docs, fmi3=fmi3)
    print(f"build-fmu: wrote {car_body_out}")
    archive(ssp_out, [
        ("SystemStructure.ssd", SYSTEM_STRUCTURE.read_bytes(), 0o644),
        (f"resources/{IDENTIFIER}.fmu", out.read_bytes(), 0o644),
        (f"resources/{CAR_BODY}.fmu", car_body_out.read_bytes(), 0o644),
    ])
    print(f"build-fmu: wrote {ssp_out}")


def main():
    parser = argparse.ArgumentParser(prog="build-fmu", description=__doc__.split("\n\n")[0])
    parser.add_argument("--table", type=pathlib.Path, help="RSGEO table to ship")
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "dist" / f"{IDENTIFIER}.fmu")
    parser.add_argument("--car-body-out", type=pathlib.Path,
                        help="the car-body FMU (default: CarBody.fmu beside --out)")
    parser.add_argument("--ssp-out", type=pathlib.Path,
                        help="the wagon's SSP (default: vehicle.ssp beside --out)")
    parser.add_argument("--fmi3-out", type=pathlib.Path,
                        help="the FMI 3.0 FMUs' and SSP's folder (default: fmi3/ beside --out)")
    parser.add_argument("--platforms",
                        help="linux64,win64,aarch64-linux (default: all where they can be built)")
    args = parser.parse_args()
    chosen = platform_list(args.platforms)
    car_body_out = args.car_body_out or args.out.parent / f"{CAR_BODY}.fmu"
    ssp_out = args.ssp_out or args.out.parent / "vehicle.ssp"
    fmi3_dir = args.fmi3_out or args.out.parent / "fmi3"
    fmi3_outs = [fmi3_dir / p.name for p in (args.out, car_body_out, ssp_out)]

    table = args.table or ROOT / "resources" / "rsgeo.dat"
    if not table.is_file():
        if args.table:
            refuse(f"contact table {table} does not exist")
        refuse(
            "the project's own contact table resources/rsgeo.dat does not exist yet; "
            "pass --table FILE (e.g. ../shared/data/reference/RSGEO_DTU_S1002_UIC60_1in40.dat)"
        )
    # The archives are written after the build: their folders are checked before it.
    for path in (args.out, car_body_out, ssp_out, *fmi3_outs):
        try:
            preflight.writable(path)
        except preflight.PreflightError as e:
            refuse(str(e))
    # The library and the command line `bogie`, which every later step of the README
    # uses and which reads a table of the user's (--table) here, so that a table the FMU
    # would refuse at fmi2ExitInitializationMode is refused before it is packed. Cargo's
    # progress shows: a first build takes minutes.
    build = subprocess.run(["cargo", "build", "--release"], cwd=ROOT)
    if build.returncode != 0:
        fail("cargo build failed")
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    library = target / "release" / platforms.native().cargo_library
    if not library.is_file():
        fail(f"{library} was not built")
    if args.table:
        fault = engine_cli.table_fault(table, target / "release" / "bogie")
        if fault is not None:
            refuse(f"the table to ship is refused by the engine's reader: {fault}")
    libraries = {platforms.native(): library.read_bytes()}
    builds = [(platforms.WIN64, platforms.build_windows_library),
              (platforms.AARCH64_LINUX, platforms.build_aarch64_library)]
    for platform, build in builds:
        if platform not in chosen:
            continue
        try:
            libraries[platform] = build(say).read_bytes()
        except platforms.Unavailable as e:
            if args.platforms:
                fail(f"{platform.name}: {e}")
            say(f"warning: left out {platform.name}: {e}")
    say("platforms: FMI 2.0 " + ", ".join(p.name for p in libraries if p.fmi2)
        + "; FMI 3.0 " + ", ".join(p.fmi3 for p in libraries))
    try:
        write_archives(args.out, car_body_out, ssp_out, libraries, table)
        write_archives(*fmi3_outs, libraries, table, fmi3=True)
    except OSError as e:  # an archive's own write: a full disk
        fail(f"cannot write {e.filename or 'an archive'}: {e.strerror or e}")
    except ConversionError as e:
        fail(f"the FMI 3.0 model description: {e}")


def command():
    """`scripts/build-fmu`: `main` with the scripts' handling of a closed pipe and of Ctrl-C."""
    cli_args.run(main, "build-fmu")


if __name__ == "__main__":
    command()
