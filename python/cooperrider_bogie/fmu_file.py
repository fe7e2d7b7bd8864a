"""An FMU file checked before a master loads it: readable (a zip with a valid model
description), for co-simulation, with a binary for this platform. FMPy meets each fault
with its own traceback (BadZipFile, XML and schema errors), or first when it loads the
binary; here each is one sentence about the file. Also what contact table an FMU, or
an archive of FMUs, ships."""

import hashlib
import io
import pathlib
import zipfile


class FmuFault(Exception):
    """What is wrong with the FMU, as the end of a sentence that names it ("… cannot be
    read (…)", "… is no co-simulation FMU", "… has no binaries/… for this platform")."""


def checked_model_description(path):
    """The model description of the co-simulation FMU `path`, or FmuFault."""
    import fmpy
    from fmpy import read_model_description

    path = pathlib.Path(path)
    if not path.is_file():
        raise FmuFault("is not a file" if path.exists() else "does not exist")
    try:
        md = read_model_description(str(path))
    except Exception as e:  # FMPy meets zip, XML and schema faults with many classes
        raise FmuFault(f"cannot be read ({type(e).__name__}: {e})") from None
    if md.coSimulation is None:
        raise FmuFault("is no co-simulation FMU")
    # FMI 3.0 names a platform by its tuple (x86_64-linux), FMI 2.0 by its folder (linux64).
    folder = fmpy.platform_tuple if md.fmiVersion.startswith("3.") else fmpy.platform
    binary = f"binaries/{folder}/{md.coSimulation.modelIdentifier}{fmpy.sharedLibraryExtension}"
    with zipfile.ZipFile(path) as z:
        binaries = sorted(n for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/"))
    if binary not in binaries:
        raise FmuFault(f"has no {binary} for this platform (its binaries: {', '.join(binaries) or 'none'})")
    return md


def shipped_table(archive):
    """SHA-256 of the contact table the bogie FMU in `archive` ships (an FMU, an SSP of
    FMUs or FMPy's container of them), or None if it has none."""
    with zipfile.ZipFile(archive) as z:
        for member in z.namelist():
            if member.endswith("resources/rsgeo.dat"):
                return hashlib.sha256(z.read(member)).hexdigest()
        for member in z.namelist():
            if member.endswith(".fmu"):
                found = shipped_table(io.BytesIO(z.read(member)))
                if found:
                    return found
    return None


def table_label(table, archive):
    """The table a run reads, as its plot names it: the file given (`table`) or the one
    `archive` ships, and its SHA-256's first 12 digits (the README lists the known ones)."""
    if table is not None:
        name, sha = pathlib.Path(table).name, hashlib.sha256(pathlib.Path(table).read_bytes()).hexdigest()
    else:
        name, sha = "the FMU's rsgeo.dat", shipped_table(archive)
    return f"table {name} (SHA-256 {sha[:12]})" if sha else "no table"
