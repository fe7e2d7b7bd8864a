"""The FMUs' Windows binaries, run under Wine through the C ABI, against their Linux
binaries: one C driver (tests/c/fmu_script.c), built for each platform, reads one script
of FMI calls and prints each call's status and values (reals as their IEEE bits), so
that the two binaries of one FMU are compared call by call, bit for bit. The library
built for aarch64 Linux, run under qemu-user, is compared the same way. Where the FMU was
built without binaries/win64, or Wine, qemu or a cross compiler is absent, these tests
are reported as not run, with the reason."""

import os
import pathlib
import re
import shutil
import struct
import subprocess
import zipfile

import pytest

from conftest import PROJECT_TABLE, ROOT
from cooperrider_bogie.platforms import wine_program
from test_fmu import narrow_table, write_table

SOURCES = ROOT / "tests" / "c"


def bits(x: float) -> str:
    return struct.pack(">d", x).hex()


def real(hex_bits: str) -> float:
    return struct.unpack(">d", bytes.fromhex(hex_bits))[0]


def windows_path(path: pathlib.Path) -> str:
    """Wine's drive Z: is the Linux root."""
    return "Z:" + str(path.resolve()).replace("/", "\\")


def linux_paths(line: str) -> str:
    """A line with each path Wine's way (Z:\\tmp\\x) written Linux's way (/tmp/x), so that
    messages naming files compare equal."""
    return re.sub(r"Z:((?:\\[^\\\s,()]+)+)", lambda m: m.group(1).replace("\\", "/"), line)


class Platform:
    """One binary of an FMU and the driver that runs it (through FMI 3.0's functions
    with `fmi3`)."""

    def __init__(self, name, driver, binary, resources, environment=None, launcher=(),
                 fmi3=False):
        self.name, self.driver, self.binary = name, driver, binary
        self.resources, self.environment, self.launcher = resources, environment, launcher
        self.fmi3 = fmi3

    def windows(self) -> bool:
        return self.name in ("win64", "x86_64-windows")

    def uri(self) -> str:
        """Where the resources are, as the standard says it: FMI 2.0's URI, FMI 3.0's
        path with its trailing separator."""
        if self.fmi3:
            return windows_path(self.resources) + "\\" if self.windows() else f"{self.resources}/"
        if self.windows():
            return "file:///" + windows_path(self.resources).replace("\\", "/")
        return self.resources.resolve().as_uri()

    def path(self, path: pathlib.Path) -> str:
        return windows_path(path) if self.windows() else str(path)

    def run(self, script: str) -> list[str]:
        binary = windows_path(self.binary) if self.windows() else str(self.binary)
        standard = ["--fmi3"] if self.fmi3 else []
        done = subprocess.run([*self.launcher, str(self.driver), *standard, binary], input=script,
                              text=True, capture_output=True, env=self.environment, timeout=600)
        assert done.returncode == 0, f"{self.name}: exit {done.returncode}\n{done.stderr[-3000:]}"
        return [linux_paths(line) for line in done.stdout.splitlines()]


def compile_driver(compiler, out):
    """tests/c/fmu_script.c built by `compiler` (gcc, a cross gcc or mingw-w64)."""
    posix = [] if str(out).endswith(".exe") else ["-D_DEFAULT_SOURCE", "-ldl"]
    subprocess.run([compiler, "-O1", "-Wall", "-Wextra", "-Werror", "-std=c11", "-o", str(out),
                    str(SOURCES / "fmu_script.c"), *posix], check=True)


@pytest.fixture
def without_mingw(monkeypatch):
    """This machine as one without mingw-w64, where this process is not root."""
    from cooperrider_bogie import platforms
    real_which = shutil.which
    monkeypatch.setattr(platforms.shutil, "which",
                        lambda name: None if name == platforms.WINDOWS_LINKER else real_which(name))
    monkeypatch.setattr(platforms.os, "geteuid", lambda: 1000)


@pytest.fixture(scope="session")
def drivers(tmp_path_factory):
    """The driver for Linux and for Windows (with the stand-in bcryptprimitives.dll beside
    it, tests/c/process_prng.c), and Wine's environment; skipped without Wine or mingw."""
    wine = wine_program()
    if wine is None:
        pytest.skip("Wine is absent (apt-get install wine64): the win64 binaries are not run")
    mingw = shutil.which("x86_64-w64-mingw32-gcc")
    if mingw is None:
        pytest.skip("mingw-w64 is absent (apt-get install gcc-mingw-w64-x86-64): no Windows "
                    "driver can be built")
    folder = tmp_path_factory.mktemp("drivers")
    compile_driver("gcc", folder / "fmu_script")
    compile_driver(mingw, folder / "fmu_script.exe")
    subprocess.run([mingw, "-O1", "-Wall", "-Werror", "-shared", "-o",
                    str(folder / "bcryptprimitives.dll"), str(SOURCES / "process_prng.c"),
                    "-lbcrypt"], check=True)
    prefix = tmp_path_factory.mktemp("wine-prefix")
    environment = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all")
    # The prefix is made once here (some seconds), not inside the first test's timing.
    subprocess.run([wine, "cmd", "/c", "exit"], env=environment, capture_output=True, timeout=300)
    return folder, wine, environment


def platforms_of(fmu: pathlib.Path, identifier: str, drivers, tmp_path_factory):
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        if f"binaries/win64/{identifier}.dll" not in names:
            pytest.skip(f"{fmu.name} carries no binaries/win64 (scripts/build-fmu said why it "
                        "left it out)")
        unpacked = tmp_path_factory.mktemp(identifier)
        z.extractall(unpacked)
    folder, wine, environment = drivers
    resources = unpacked / "resources"
    resources.mkdir(exist_ok=True)
    linux = Platform("linux64", folder / "fmu_script",
                     unpacked / "binaries" / "linux64" / f"{identifier}.so", resources)
    windows = Platform("win64", folder / "fmu_script.exe",
                       unpacked / "binaries" / "win64" / f"{identifier}.dll", resources,
                       environment, (wine,))
    return linux, windows


@pytest.fixture(scope="session")
def bogie(fmu_path, model, drivers, tmp_path_factory):
    md, _ = model
    return md, platforms_of(fmu_path, "CooperriderBogie", drivers, tmp_path_factory)


@pytest.fixture(scope="session")
def car_body(car_body_path, car_body_model, drivers, tmp_path_factory):
    md, _ = car_body_model
    return md, platforms_of(car_body_path, "CarBody", drivers, tmp_path_factory)


def references(md, causality=None, names=None):
    return {v.name: v.valueReference for v in md.modelVariables
            if (causality is None or v.causality == causality) and (names is None or v.name in names)}


def real_outputs(md):
    return [v.valueReference for v in md.modelVariables
            if v.causality == "output" and v.type == "Real"]


def started(md, platform, instance=0, real_values=None, strings=None):
    """The lines that instantiate and initialise `instance`."""
    vr = references(md)
    lines = [f"instantiate {instance} {md.guid} {platform.uri()}",
             f"setup {instance} {bits(0.0)} -", f"enter {instance}"]
    for name, value in (real_values or {}).items():
        lines.append(f"set_real {instance} {vr[name]} {bits(value)}")
    for name, value in (strings or {}).items():
        lines.append(f"set_string {instance} {vr[name]} {value}")
    lines.append(f"exit {instance}")
    return lines


def steps(instance, t0, h, n, read=()):
    """n steps of h from t0, reading the reals `read` after each."""
    lines = []
    for k in range(n):
        lines.append(f"step {instance} {bits(t0 + k * h)} {bits(h)}")
        if read:
            lines.append(f"get_real {instance} " + " ".join(map(str, read)))
    return lines


def both(platforms, script_of):
    """Each platform's output of the script `script_of(platform)`."""
    return [p.run("\n".join(script_of(p)) + "\n") for p in platforms]


def test_the_fmus_carry_linux64_and_win64_binaries_exporting_every_function(
        fmu_path, car_body_path, tmp_path):
    """Both FMUs carry both binaries, and the DLL exports the same 34 fmi2 functions as
    the shared object (read from their symbol tables with binutils)."""
    objdump = shutil.which("x86_64-w64-mingw32-objdump")
    for path, identifier in [(fmu_path, "CooperriderBogie"), (car_body_path, "CarBody")]:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            if f"binaries/win64/{identifier}.dll" not in names:
                pytest.skip(f"{path.name} carries no binaries/win64")
            assert f"binaries/linux64/{identifier}.so" in names
            z.extractall(tmp_path / identifier)
        if objdump is None:
            continue
        folder = tmp_path / identifier / "binaries"
        linux = subprocess.run(["nm", "-D", "--defined-only", str(folder / "linux64" / f"{identifier}.so")],
                               capture_output=True, text=True, check=True).stdout
        windows = subprocess.run([objdump, "-p", str(folder / "win64" / f"{identifier}.dll")],
                                 capture_output=True, text=True, check=True).stdout
        ours = set(re.findall(r"\b(fmi2\w+)\b", linux))
        theirs = set(re.findall(r"\b(fmi2\w+)\b", windows))
        assert len(ours) == 34 and theirs == ours, sorted(ours ^ theirs)


def test_a_5_s_run_at_135_m_per_s_gives_every_output_bit_for_bit_on_both(bogie):
    md, platforms = bogie
    outputs = real_outputs(md)
    linux, windows = both(platforms, lambda p: [
        *started(md, p, real_values={"V": 135.0}),
        *steps(0, 0.0, 0.01, 500, read=outputs),
        "terminate 0", "free 0"])
    assert len([line for line in linux if line.startswith("get_real 0 ok")]) == 500
    assert windows == linux, first_difference(linux, windows)
    # The run hunts: the last front.y is millimetres from the centre line.
    last = [line for line in linux if line.startswith("get_real")][-1]
    front_y = dict(item.split("=") for item in last.split()[3:])[str(references(md)["front.y"])]
    assert abs(real(front_y)) > 1e-3


def first_difference(a, b):
    for k, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return f"line {k}: linux {x[:200]!r} windows {y[:200]!r}"
    return f"lengths {len(a)} and {len(b)}"


def test_the_calling_sequence_states_and_their_serialization_agree(bogie):
    """Initialise, step, take the state, serialize it, step on, go back by the state and
    by its bytes, reset and start again: each call's status and values are the same on
    both, and going back replays the run bit for bit."""
    md, platforms = bogie
    read = [references(md)[n] for n in ("front.y", "rear.psi", "frame.y", "front.left.Y_over_Q")]
    linux, windows = both(platforms, lambda p: [
        *started(md, p, real_values={"V": 120.0}),
        *steps(0, 0.0, 0.05, 10),
        "get_state 0 1", "serialize 0 1",
        *steps(0, 0.5, 0.05, 4, read=read),
        "set_state 0 1", *steps(0, 0.5, 0.05, 4, read=read),
        "deserialize 0 1", "set_state 0 1", *steps(0, 0.5, 0.05, 4, read=read),
        "free_state 0 1",
        "corrupt 1 40 7", "deserialize 0 1", "truncate 1 10", "deserialize 0 1",
        "reset 0", f"setup 0 {bits(0.0)} -", "enter 0", "exit 0", *steps(0, 0.0, 0.05, 2, read=read),
        "terminate 0", "free 0"])
    assert windows == linux, first_difference(linux, windows)
    after = [line for line in linux if line.startswith("get_real")]
    assert after[0:4] == after[4:8] == after[8:12], "going back by the state did not replay the run"
    results = [line for line in linux if line.startswith("deserialize")]
    assert results[0] == "deserialize 0 ok"
    assert results[1:] == ["deserialize 0 error", "deserialize 0 error"], results
    assert any(line.startswith("serialize 0 ok") for line in linux)


def test_a_bad_contact_table_is_an_error_naming_the_file_on_both(bogie, tmp_path):
    md, platforms = bogie
    bad = tmp_path / "bad.dat"
    write_table(bad, ["0 1 2 3"])
    for platform in platforms:
        out = platform.run("\n".join([
            *started(md, platform, strings={"contact_table": platform.path(bad)}),
            f"step 0 {bits(0.0)} {bits(0.1)}", "free 0"]) + "\n")
        assert "exit 0 error" in out, (platform.name, out)
        assert "step 0 error" in out, (platform.name, out)
        messages = [line for line in out if line.startswith("log 0 error")]
        assert any("bad.dat: line 3: has 4 columns, expected 13" in m for m in messages), \
            (platform.name, messages)


def test_derailment_is_discard_at_the_same_step_on_both(bogie, tmp_path):
    md, platforms = bogie
    table = tmp_path / "narrow.dat"
    narrow_table(PROJECT_TABLE, table, 0.002)
    outs = both(platforms, lambda p: [
        *started(md, p, strings={"contact_table": p.path(table)}),
        *steps(0, 0.0, 0.01, 2500), "free 0"])
    for out in outs:
        assert "step 0 discard" in out
    stepped = [[line for line in out if line.startswith("step")] for out in outs]
    assert stepped[0] == stepped[1]
    first = stepped[0].index("step 0 discard")
    assert 0 < first < 2499
    # After the discard the instance is terminated: every later step is refused.
    assert set(stepped[0][first + 1:]) <= {"step 0 error"}
    logs = [[line for line in out if line.startswith("log 0 discard")] for out in outs]
    assert logs[0] and "left the contact table" in logs[0][0]
    assert logs[0] == logs[1]


def test_two_instances_interleaved_each_give_their_own_run(bogie):
    md, platforms = bogie
    read = [references(md)["front.y"]]
    linux, windows = both(platforms, lambda p: [
        *started(md, p, 0, real_values={"V": 135.0}),
        *started(md, p, 1, real_values={"V": 40.0}),
        *[line for k in range(50) for line in
          (steps(0, k * 0.02, 0.02, 1, read) + steps(1, k * 0.02, 0.02, 1, read))],
        *started(md, p, 2, real_values={"V": 135.0}), *steps(2, 0.0, 0.02, 50, read),
        "free 0", "free 1", "free 2"])
    assert windows == linux, first_difference(linux, windows)
    values = {k: [line.split()[-1] for line in linux if line.startswith(f"get_real {k} ok")]
              for k in range(3)}
    assert values[0] == values[2], "a second live instance changed the first one's run"
    assert values[0] != values[1]


def test_the_car_body_fmu_agrees_bit_for_bit(car_body):
    md, platforms = car_body
    inputs = [v.valueReference for v in md.modelVariables if v.causality == "input"
              and v.type == "Real" and v.name != "V"]
    outputs = real_outputs(md)
    assert inputs and outputs
    linux, windows = both(platforms, lambda p: [
        *started(md, p, real_values={"V": 40.0}),
        *[line for k in range(200) for line in
          ([f"set_real 0 {r} {bits(1e3 * ((k * 7 + j) % 11 - 5))}" for j, r in enumerate(inputs)]
           + steps(0, k * 0.005, 0.005, 1, outputs))],
        "terminate 0", "free 0"])
    assert windows == linux, first_difference(linux, windows)
    assert len([line for line in linux if line.startswith("get_real 0 ok")]) == 200


@pytest.fixture(scope="session")
def windows_command_line(drivers):
    from cooperrider_bogie import platforms
    try:
        built = platforms.build_windows_command_line(lambda message: print(message))
    except platforms.Unavailable as e:
        pytest.skip(f"bogie.exe cannot be built here: {e}")
    # Beside the stand-in bcryptprimitives.dll, as the driver.
    folder, _, _ = drivers
    shutil.copy(built, folder / "bogie.exe")
    return folder / "bogie.exe"


def test_the_command_line_on_windows_writes_the_linux_csv_byte_for_byte(
        windows_command_line, drivers, bogie_cli, tmp_path):
    """`bogie simulate` for a second of flange hunting at 135 m/s, under Wine and on
    Linux: the same CSV, byte for byte, and the same last line."""
    _, wine, environment = drivers
    ours, theirs = tmp_path / "linux.csv", tmp_path / "windows.csv"
    common = ["simulate", "--t-end", "1", "--output-interval", "0.01"]
    linux = subprocess.run([str(bogie_cli), *common, "--table", str(PROJECT_TABLE), "--out",
                            str(ours)], capture_output=True, text=True)
    windows = subprocess.run([wine, str(windows_command_line), *common, "--table",
                              windows_path(PROJECT_TABLE), "--out", windows_path(theirs)],
                             capture_output=True, text=True, env=environment, timeout=600)
    assert linux.returncode == 0, linux.stderr
    assert windows.returncode == 0, windows.stderr
    assert theirs.read_bytes() == ours.read_bytes()
    assert windows.stderr.splitlines()[-1] == linux.stderr.splitlines()[-1]
    rows = ours.read_text().splitlines()
    assert len(rows) == 102 and rows[0].startswith("time,V,front.y,")
    # And a refused input is status 2 with its message there too.
    refused = subprocess.run([wine, str(windows_command_line), "simulate", "--speed", "-1",
                              "--out", windows_path(tmp_path / "x.csv")],
                             capture_output=True, text=True, env=environment, timeout=600)
    assert refused.returncode == 2, refused.stderr
    assert "bogie: error:" in refused.stderr and "-1" in refused.stderr


def test_missing_cross_tools_are_named_with_their_packages(without_mingw):
    """Without mingw-w64, and not as root, the Windows build is unavailable, saying what
    is missing and which package brings it; build-fmu then leaves win64 out."""
    from cooperrider_bogie import platforms
    with pytest.raises(platforms.Unavailable) as e:
        platforms.build_windows_library(lambda message: None)
    assert "x86_64-w64-mingw32-gcc (gcc-mingw-w64-x86-64)" in str(e.value)
    assert "apt-get install" in str(e.value)


@pytest.mark.parametrize("option, message", [
    ("foo", "--platforms 'foo': choose from linux64,win64"),
    ("win64", "--platforms 'win64': linux64 is always built"),
    ("darwin64", "another machine's own platform needs that machine"),
])
def test_build_fmu_refuses_platforms_it_cannot_build_here(option, message, tmp_path):
    done = subprocess.run([str(ROOT / "scripts" / "build-fmu"), "--platforms", option, "--out",
                           str(tmp_path / "x.fmu")], capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr
    assert not (tmp_path / "x.fmu").exists()


def test_the_wagon_fmu_runs_the_same_on_both(fmu_path, drivers, tmp_path_factory):
    """Wagon.fmu, FMPy's container around the three FMUs, carries win64 beside linux64,
    and a second of the wagon at 135 m/s gives the same outputs bit for bit on both."""
    from fmpy import read_model_description

    from cooperrider_bogie import build_wagon_fmu as builder
    wagon = tmp_path_factory.mktemp("wagon") / "Wagon.fmu"
    builder.build(fmu_path.parent / "vehicle.ssp", wagon)
    md = read_model_description(str(wagon))
    platforms = platforms_of(wagon, md.coSimulation.modelIdentifier, drivers, tmp_path_factory)
    outputs = real_outputs(md)
    linux, windows = both(platforms, lambda p: [
        *started(md, p, real_values={"V": 135.0}),
        *steps(0, 0.0, 0.01, 100, read=outputs),
        "terminate 0", "free 0"])
    # The container logs its FMUs' calls with their addresses: the calls' results compare.
    linux, windows = ([line for line in out if not line.startswith("log ")]
                      for out in (linux, windows))
    assert windows == linux, first_difference(linux, windows)
    assert len([line for line in linux if line.startswith("get_real 0 ok")]) == 100
    assert "step 0 ok" in linux


def test_build_fmu_without_the_cross_tools_leaves_win64_out_and_says_why(
        without_mingw, monkeypatch, tmp_path, capsys, fmu_path):
    """Where the Windows build cannot run (here: no mingw-w64, not root), build-fmu still
    writes both FMUs with linux64, and its warning names what is missing; asked for
    win64 by name, it fails instead."""
    from cooperrider_bogie import build_fmu
    out = tmp_path / "CooperriderBogie.fmu"
    monkeypatch.setattr("sys.argv", ["build-fmu", "--out", str(out)])
    build_fmu.main()
    err = capsys.readouterr().err
    assert "build-fmu: warning: left out win64: missing the linker x86_64-w64-mingw32-gcc" in err
    assert "build-fmu: platforms: FMI 2.0 linux64; FMI 3.0 x86_64-linux" in err
    for name in ("CooperriderBogie.fmu", "CarBody.fmu"):
        with zipfile.ZipFile(tmp_path / name) as z:
            binaries = [n for n in z.namelist() if n.startswith("binaries/")]
        assert binaries == [f"binaries/linux64/{name[:-4]}.so"], binaries
        with zipfile.ZipFile(tmp_path / "fmi3" / name) as z:
            binaries = [n for n in z.namelist() if n.startswith("binaries/")]
        assert f"binaries/x86_64-linux/{name[:-4]}.so" in binaries, binaries
        assert not any("windows" in n for n in binaries), binaries
    monkeypatch.setattr("sys.argv", ["build-fmu", "--out", str(tmp_path / "b.fmu"),
                                     "--platforms", "linux64,win64"])
    with pytest.raises(SystemExit) as e:
        build_fmu.main()
    assert e.value.code == 1
    assert "build-fmu: error: win64: missing the linker" in capsys.readouterr().err


def test_the_stability_analysis_on_windows_gives_the_linux_figures(
        windows_command_line, drivers, bogie_cli):
    """`bogie stability --json` on the project's table, whose v_S and ramp figures move
    with the last bit of any elementary function: under Wine every figure and every
    search run's amplitude equals Linux's."""
    import json
    _, wine, environment = drivers
    linux = subprocess.run([str(bogie_cli), "stability", "--json", "--table", str(PROJECT_TABLE)],
                           capture_output=True, text=True, timeout=600)
    windows = subprocess.run([wine, str(windows_command_line), "stability", "--json", "--table",
                              windows_path(PROJECT_TABLE)], capture_output=True, text=True,
                             env=environment, timeout=600)
    assert linux.returncode == 0, linux.stderr
    assert windows.returncode == 0, windows.stderr
    ours, theirs = json.loads(linux.stdout), json.loads(windows.stdout)
    for report in (ours, theirs):
        del report["seconds"], report["table"]
    assert theirs == ours
    assert 45 < ours["v_C"][0] < 46 and ours["v_S"][0] > 120


def test_the_aarch64_build_computes_the_x86_64_numbers_bit_for_bit(model, tmp_path_factory):
    """The library built for aarch64 Linux (which no FMI 2.0 folder takes: the FMI 3.0
    FMUs carry it), driven under qemu-user by the same driver and script through FMI
    2.0's functions: the 5 s at 135 m/s on the project's table, every output, equal to the
    x86-64 binary's."""
    from cooperrider_bogie import platforms
    qemu, gcc = shutil.which(platforms.QEMU_AARCH64), shutil.which(platforms.AARCH64_LINKER)
    if qemu is None or gcc is None:
        pytest.skip("qemu-user or gcc-aarch64-linux-gnu is absent (apt-get install qemu-user "
                    "gcc-aarch64-linux-gnu): the aarch64 build is not run")
    try:
        library = platforms.build_aarch64_library(lambda message: print(message))
    except platforms.Unavailable as e:
        pytest.skip(f"the aarch64 library cannot be built here: {e}")
    md, unpacked = model
    unpacked = pathlib.Path(unpacked)
    folder = tmp_path_factory.mktemp("aarch64")
    for compiler, name in (("gcc", "fmu_script"), (gcc, "fmu_script_aarch64")):
        compile_driver(compiler, folder / name)
    resources = unpacked / "resources"
    linux = Platform("linux64", folder / "fmu_script",
                     unpacked / "binaries" / "linux64" / "CooperriderBogie.so", resources)
    arm = Platform("aarch64", folder / "fmu_script_aarch64", library, resources,
                   launcher=(qemu, "-L", str(platforms.AARCH64_SYSROOT)))
    outputs = real_outputs(md)
    ours, theirs = both((linux, arm), lambda p: [
        *started(md, p, real_values={"V": 135.0}),
        *steps(0, 0.0, 0.01, 500, read=outputs),
        "terminate 0", "free 0"])
    assert len([line for line in ours if line.startswith("get_real 0 ok")]) == 500
    assert theirs == ours, first_difference(ours, theirs)


# ---------------------------------------------------------------------------------
# The FMI 3.0 FMUs: each of their binaries through FMI 3.0's functions
# ---------------------------------------------------------------------------------

@pytest.fixture(scope="session")
def fmi3_bogie(fmu_path, model, tmp_path_factory):
    """The FMI 3.0 bogie's binaries that can run here, each with its driver: x86_64-linux
    always, x86_64-windows under Wine and aarch64-linux under qemu-user where the FMU
    carries them and the runner and cross compiler are present."""
    from cooperrider_bogie import platforms
    md, _ = model
    unpacked = tmp_path_factory.mktemp("fmi3-bogie")
    with zipfile.ZipFile(fmu_path.parent / "fmi3" / "CooperriderBogie.fmu") as z:
        z.extractall(unpacked)
    folder = tmp_path_factory.mktemp("fmi3-drivers")
    resources = unpacked / "resources"
    binaries = unpacked / "binaries"
    compile_driver("gcc", folder / "fmu_script")
    found = {"x86_64-linux": Platform("x86_64-linux", folder / "fmu_script",
                                      binaries / "x86_64-linux" / "CooperriderBogie.so", resources,
                                      fmi3=True)}
    missing = {}
    wine, mingw = wine_program(), shutil.which("x86_64-w64-mingw32-gcc")
    if not (binaries / "x86_64-windows").is_dir():
        missing["x86_64-windows"] = "the FMU carries no binaries/x86_64-windows"
    elif wine is None or mingw is None:
        missing["x86_64-windows"] = "Wine or mingw-w64 is absent (apt-get install wine64 gcc-mingw-w64-x86-64)"
    else:
        compile_driver(mingw, folder / "fmu_script.exe")
        subprocess.run([mingw, "-O1", "-shared", "-o", str(folder / "bcryptprimitives.dll"),
                        str(SOURCES / "process_prng.c"), "-lbcrypt"], check=True)
        environment = dict(os.environ, WINEPREFIX=str(tmp_path_factory.mktemp("wine3")),
                           WINEDEBUG="-all")
        subprocess.run([wine, "cmd", "/c", "exit"], env=environment, capture_output=True, timeout=300)
        found["x86_64-windows"] = Platform(
            "x86_64-windows", folder / "fmu_script.exe",
            binaries / "x86_64-windows" / "CooperriderBogie.dll", resources, environment, (wine,),
            fmi3=True)
    qemu, gcc = shutil.which(platforms.QEMU_AARCH64), shutil.which(platforms.AARCH64_LINKER)
    if not (binaries / "aarch64-linux").is_dir():
        missing["aarch64-linux"] = "the FMU carries no binaries/aarch64-linux"
    elif qemu is None or gcc is None:
        missing["aarch64-linux"] = "qemu-user or gcc-aarch64-linux-gnu is absent"
    else:
        compile_driver(gcc, folder / "fmu_script_aarch64")
        found["aarch64-linux"] = Platform(
            "aarch64-linux", folder / "fmu_script_aarch64",
            binaries / "aarch64-linux" / "CooperriderBogie.so", resources,
            launcher=(qemu, "-L", str(platforms.AARCH64_SYSROOT)), fmi3=True)
    return md, found, missing


def fmi3_platform(fmi3_bogie, name):
    md, found, missing = fmi3_bogie
    if name not in found:
        pytest.skip(f"{name}: {missing[name]}")
    return md, found["x86_64-linux"], found[name]


def test_the_fmi3_fmu_runs_the_fmi2_numbers_on_x86_64_linux(fmi3_bogie, model):
    """The FMI 3.0 functions of the x86-64 binary against its FMI 2.0 functions: the
    same 5 s at 135 m/s, every output after every step, bit for bit."""
    md, unpacked = model
    md3, found, _ = fmi3_bogie
    fmi3 = found["x86_64-linux"]
    fmi2 = Platform("linux64", fmi3.driver, pathlib.Path(unpacked) / "binaries" / "linux64" /
                    "CooperriderBogie.so", pathlib.Path(unpacked) / "resources")
    outputs = real_outputs(md)
    runs = both((fmi2, fmi3), lambda p: [
        *started(md, p, real_values={"V": 135.0}),
        *steps(0, 0.0, 0.01, 500, read=outputs), "terminate 0", "free 0"])
    values = [[line for line in run if line.startswith("get_real")] for run in runs]
    assert len(values[0]) == 500 and values[1] == values[0], first_difference(*values)
    reports = [line for line in runs[1] if line.startswith("step")]
    assert len(reports) == 500
    assert all(line.startswith("step 0 ok event=0 terminate=0 early=0 ") for line in reports)


@pytest.mark.parametrize("name", ["x86_64-windows", "aarch64-linux"])
def test_each_fmi3_binary_gives_the_x86_64_linux_numbers_bit_for_bit(fmi3_bogie, name):
    """The FMI 3.0 bogie's Windows binary under Wine and its aarch64 binary under qemu,
    through FMI 3.0's functions: the 5 s at 135 m/s with every output, states and their
    bytes replayed, equal to x86_64-linux's line by line."""
    md, linux, other = fmi3_platform(fmi3_bogie, name)
    outputs = real_outputs(md)
    read = [references(md)[n] for n in ("front.y", "rear.psi", "frame.y")]
    script = lambda p: [  # noqa: E731
        *started(md, p, real_values={"V": 135.0}),
        *steps(0, 0.0, 0.01, 500, read=outputs),
        "get_state 0 1", "serialize 0 1", *steps(0, 5.0, 0.05, 4, read=read),
        "deserialize 0 1", "set_state 0 1", *steps(0, 5.0, 0.05, 4, read=read),
        "corrupt 1 40 7", "deserialize 0 1",
        "terminate 0", "free 0"]
    ours, theirs = both((linux, other), script)
    assert len([line for line in ours if line.startswith("get_real 0 ok")]) == 508
    assert theirs == ours, first_difference(ours, theirs)
    replay = [line for line in ours if line.startswith("get_real 0 ok")][-8:]
    assert replay[:4] == replay[4:]
    assert any(line.startswith("deserialize 0 error") for line in ours)


@pytest.mark.parametrize("name", ["x86_64-linux", "x86_64-windows", "aarch64-linux"])
def test_derailment_returns_early_on_every_fmi3_binary(fmi3_bogie, name, tmp_path):
    """A wheel off a narrowed table ends the step early at the last accepted state where
    the master allows it (fmi3OK, earlyReturn, terminateSimulation), and is a discard
    where it does not: the same instant and outputs on each binary."""
    md, linux, other = fmi3_platform(fmi3_bogie, name)
    table = tmp_path / "narrow.dat"
    narrow_table(PROJECT_TABLE, table, 0.002)
    outputs = [references(md)[n] for n in ("front.y", "rear.y", "time")]

    def script(p, early):
        lines = started(md, p, strings={"contact_table": p.path(table)})
        lines[0] += " early" if early else ""
        return [*lines, *steps(0, 0.0, 0.01, 8, read=outputs), "terminate 0", "free 0"]

    for early in (True, False):
        ours, theirs = both((linux, other), lambda p: script(p, early))
        assert theirs == ours, first_difference(ours, theirs)
        ended = [line for line in ours if "terminate=1" in line]
        assert ended, ours
        expected = "step 0 ok event=0 terminate=1 early=1" if early else \
            "step 0 discard event=0 terminate=1 early=0"
        assert ended[0].startswith(expected), ended[0]
        last = ended[0].split("last=")[1]
        after = ours[ours.index(ended[0]) + 1]
        assert after.startswith("get_real 0 ok") and after.endswith(f"={last}"), after
        later = [line for line in ours[ours.index(ended[0]) + 1:] if line.startswith("step 0")]
        assert later and all(line.startswith("step 0 error") for line in later), later
