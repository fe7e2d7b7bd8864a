"""The FMU as importers see it: FMPy's validator and simulate_fmu, fmutool, FMU2Slave
driven step by step, FMU states, the calling-sequence state machine and bad input.

Everything runs on the FMU as shipped (the project's own table); the tests named
`..._on_the_reference_table` check the figures the spec states for the third-party
reference table and are skipped, saying why, when ../shared/ is absent."""

import csv
import math
import pathlib
import random
import subprocess
import sys
import threading
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from cooperrider_bogie.cli_args import REFUSED_STATUS
from conftest import PROJECT_TABLE, ROOT, STEP_SEQUENCE_BAR, Slave, build_fmu

WARNING, DISCARD, ERROR = 1, 2, 3
LATERAL = ["front.y", "rear.y", "frame.y"]


def test_validate_fmu_finds_no_problem(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_fmutool_check_passes(fmu_path):
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    run = subprocess.run([str(fmutool), "-input", str(fmu_path), "-check"], capture_output=True, text=True)
    output = run.stdout + run.stderr
    assert run.returncode == 0, output
    assert "seems to be compliant with FMI-2.0" in output, output
    assert "No semantic error against the FMI-2 standard" in output, output
    assert not [line for line in output.splitlines() if line.startswith(("ERROR", "WARNING"))], output


def test_archive_layout_and_reproducible_packaging(fmu_path, tmp_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = z.namelist()
        assert names == sorted(names)
        for required in ["modelDescription.xml", "binaries/linux64/CooperriderBogie.so",
                         "resources/rsgeo.dat", "documentation/index.html"]:
            assert required in names
        assert all(i.date_time == (1980, 1, 1, 0, 0, 0) for i in z.infolist())
        doc = z.read("documentation/index.html").decode()
        for name in ["V", "front.y_start", "contact_table", "front.left.Y_over_Q", "accepted_steps"]:
            assert f"<td>{name}</td>" in doc
    again = build_fmu(tmp_path / "again.fmu")
    assert again.read_bytes() == fmu_path.read_bytes(), "packaging is not reproducible"


def test_packaging_refuses_a_table_the_fmu_would_refuse_and_an_unwritable_archive(fmu_path, tmp_path):
    """A damaged table was packed as it was: the build said "wrote", and the FMU failed
    first at fmi2ExitInitializationMode. An unwritable --out failed after the build with
    a traceback."""
    damaged = tmp_path / "damaged.dat"
    lines = PROJECT_TABLE.read_text().splitlines(keepends=True)
    del lines[1760]  # a row lost: the reader names the gap it leaves
    damaged.write_text("".join(lines))
    out = tmp_path / "dist"
    for argv, message in [
        (["--table", str(damaged), "--out", str(out / "b.fmu")],
         f"build-fmu: error: the table to ship is refused by the engine's reader: contact table {damaged}: "
         "line 1761: "),
        (["--out", "/proc/no/b.fmu"], "build-fmu: error: cannot write /proc/no/b.fmu: "),
        (["--out", str(out / "b.fmu"), "--ssp-out", "/proc/no/vehicle.ssp"],
         "build-fmu: error: cannot write /proc/no/vehicle.ssp: "),
    ]:
        run = subprocess.run([str(ROOT / "scripts" / "build-fmu"), *argv], capture_output=True, text=True,
                             timeout=600)
        assert run.returncode == REFUSED_STATUS, run.stderr
        assert message in run.stderr and "Traceback" not in run.stderr, run.stderr
        assert not list(out.glob("*.*")), "an archive was written"


def test_shipped_fmu_carries_the_project_table_and_matches_the_engine(fmu_path, tmp_path):
    with zipfile.ZipFile(fmu_path) as z:
        assert z.read("resources/rsgeo.dat") == PROJECT_TABLE.read_bytes()
    r = simulate_fmu(str(fmu_path), stop_time=2, output_interval=0.01, output=LATERAL)
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    csv_path = tmp_path / "engine.csv"
    # The command line's default table is the same resources/rsgeo.dat.
    subprocess.run([str(ROOT / "target" / "release" / "bogie"), "simulate", "--t-end", "2",
                    "--output-interval", "0.01", "--out", str(csv_path)], check=True, capture_output=True,
                   cwd=ROOT)
    engine = read_engine_csv(csv_path)
    assert np.array_equal(engine["time"], r["time"])
    # With the nominal geometry the wheelsets reach their flanges within 0.2 s
    # (docs/contact-table.md); before that, the two step sequences (the FMU lands on every
    # communication point) agree to atol. After it, each flange impact shifts the phase
    # of the cycle a little (measured: 1e-5 m after 2 s), so the rest is compared by its
    # amplitude only.
    before_flange = r["time"] <= 0.1
    for name in LATERAL:
        assert np.abs(r[name] - engine[name])[before_flange].max() < 1e-6, name
        assert abs(np.abs(r[name]).max() - np.abs(engine[name]).max()) < 1e-5, name
    assert np.abs(r["front.y"]).max() > 5e-3, "flange hunting with the nominal table"


def check_decay_at_40(fmu, start):
    r = simulate_fmu(str(fmu), stop_time=10, output_interval=0.01, start_values={"V": 40.0, **start},
                     output=LATERAL + ["V_actual"])
    late = r["time"] >= 9
    for name in LATERAL:
        assert np.abs(r[name][late]).max() < 1e-9, name
    assert np.all(r["V_actual"] == 40.0)


def test_simulate_fmu_decays_at_40_m_per_s(fmu_path):
    # On the project's table a disturbance within the tread contact (its first contact
    # jump is at 0.22 mm) dies out at 40 m/s (tests/behaviour.rs has the 1 mm case).
    check_decay_at_40(fmu_path, {"front.y_start": 1e-4})


def test_simulate_fmu_decays_at_40_m_per_s_on_the_reference_table(reference_fmu_path):
    check_decay_at_40(reference_fmu_path, {})


def read_engine_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(v) for v in row] for row in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def fmu_and_engine_at_135(fmu, table, bogie_cli, tmp_path):
    r = simulate_fmu(str(fmu), stop_time=25, output_interval=0.01, output=LATERAL)
    csv_path = tmp_path / "engine.csv"
    subprocess.run([str(bogie_cli), "simulate", "--table", str(table), "--output-interval", "0.01",
                    "--out", str(csv_path)], check=True, capture_output=True)
    engine = read_engine_csv(csv_path)
    assert np.array_equal(engine["time"], r["time"])
    late = r["time"] >= 20
    settled = []
    for result in (r, engine):
        y = result["front.y"][late]
        settled.append(((y.max() - y.min()) / 2, (y.max() + y.min()) / 2))
    return r, engine, settled


def test_simulate_fmu_hunts_at_135_and_matches_the_engine(fmu_path, bogie_cli, tmp_path):
    r, engine, [(amplitude, offset), (engine_amplitude, engine_offset)] = fmu_and_engine_at_135(
        fmu_path, PROJECT_TABLE, bogie_cli, tmp_path)
    assert amplitude > 5e-3, f"no flange hunting: amplitude {amplitude}"
    # The project's table crosses contact jumps twice per period, so two step sequences
    # (the FMU lands on every communication point) part in phase along the cycle:
    # compared by the settled cycle, to the 0.5 % of the amplitude within which the
    # engine's own tolerance test holds the integrator error (tests/behaviour.rs).
    print(f"135 m/s: FMU amplitude {amplitude:.5e} offset {offset:.2e}; "
          f"engine {engine_amplitude:.5e} {engine_offset:.2e}")
    assert abs(amplitude - engine_amplitude) < 5e-3 * amplitude
    assert abs(offset - engine_offset) < 5e-3 * amplitude


def test_simulate_fmu_hunts_at_135_and_matches_the_engine_on_the_reference_table(
        reference_fmu_path, reference_table, bogie_cli, tmp_path):
    r, engine, [(amplitude, offset), _] = fmu_and_engine_at_135(
        reference_fmu_path, reference_table, bogie_cli, tmp_path)
    assert amplitude > 4e-3, f"no hunting: amplitude {amplitude}"
    assert abs(offset) > 0.05 * amplitude, "hunting at 135 m/s is asymmetric"
    growth = r["time"] <= 5
    for name in LATERAL:
        difference = np.abs(r[name] - engine[name])
        print(f"{name}: FMU vs engine, max difference {difference[growth].max():.3e} m (0-5 s), "
              f"{difference.max():.3e} m (0-25 s)")
        # The FMU lands a step on every communication point, the engine steps freely:
        # two step sequences at rtol = atol = 1e-6. Same bounds as the engine's own
        # tolerance test: atol in the growth phase, 10 atol along the limit cycle.
        assert difference[growth].max() < 1e-6, name
        assert difference.max() < 1e-5, name


def lateral_after_steps(model, steps, speed=135.0, tolerance=1e-6):
    s = Slave(model)
    s.start(real={"V": speed, "rel_tol": tolerance, "abs_tol": tolerance})
    t = 0.0
    for h in steps:
        s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    values = s.real(*LATERAL)
    last = s.fmu.getRealStatus(2)  # fmi2LastSuccessfulTime
    accepted, rejected, evaluations = s.fmu.getInteger(
        [s.vr[n] for n in ["accepted_steps", "rejected_steps", "rhs_evaluations"]])
    # Start (1) and first-step choice (1), then 6 per attempted step (FSAL): an unchanged
    # input at a communication point does not restart the integrator.
    assert evaluations == 2 + 6 * (accepted + rejected)
    s.close()
    return np.array(values), t, last


def test_varying_communication_steps_give_the_one_long_run(model):
    pattern = [0.003, 0.017, 0.01, 0.0005, 0.0495, 0.02]
    steps = pattern * 30  # 3 s
    differences = []
    for tolerance in [1e-6, 1e-9]:
        varied, t, last = lateral_after_steps(model, steps, tolerance=tolerance)
        single, t1, _ = lateral_after_steps(model, [t], tolerance=tolerance)
        assert abs(last - t) < 1e-12
        differences.append(np.abs(varied - single).max())
        print(f"tolerance {tolerance:g}: varied vs single communication step over {t:.3f} s: "
              f"{differences[-1]:.3e} m")
    assert np.abs(single).max() > 1e-3, "the motion is not trivial"
    # Two step sequences at the same tolerance (see STEP_SEQUENCE_BAR) ...
    assert differences[0] < STEP_SEQUENCE_BAR, differences
    # ... and the difference is the integrators' error: it shrinks with the tolerance
    # (a factor 1000 in tolerance gives at least 10 at 5th order).
    assert differences[1] < differences[0] / 10, differences


def all_outputs(s):
    names = [v.name for v in s.md.modelVariables if v.causality == "output" and v.type == "Real"]
    return s.fmu.getReal([s.vr[n] for n in names]) + list(
        s.fmu.getInteger([s.vr[n] for n in ["accepted_steps", "rejected_steps", "rhs_evaluations"]]))


def test_fmu_state_replays_bit_identically_and_serializes(model):
    s = Slave(model).start()
    s.fmu.doStep(0.0, 1.0)
    state = s.fmu.getFMUstate()
    s.fmu.doStep(1.0, 0.5)
    first = all_outputs(s)
    s.fmu.setFMUstate(state)
    assert s.fmu.getRealStatus(2) == 1.0
    s.fmu.doStep(1.0, 0.5)
    assert all_outputs(s) == first
    # Serialized, into a fresh instance.
    data = s.fmu.serializeFMUstate(state)
    other = Slave(model, name="other").start()
    restored = other.fmu.deSerializeFMUstate(data)
    other.fmu.setFMUstate(restored)
    other.fmu.doStep(1.0, 0.5)
    assert all_outputs(other) == first
    # Round trip: the bytes of the restored state are the bytes saved.
    assert other.fmu.serializeFMUstate(restored) == data
    other.fmu.freeFMUstate(restored)
    s.fmu.freeFMUstate(state)
    s.close()
    other.close()


def test_outputs_read_one_at_a_time_follow_every_change_of_the_run(model):
    # The FMU computes its Real outputs once per state of the run and keeps them for
    # every read until the run changes. Read one variable per call, they must be what one
    # call for all gives, and follow each change: a rebuilt initial state, a step, a
    # tuned parameter, an FMU state set, one deserialized.
    s = Slave(model)
    f = s.fmu
    vrs = [v.valueReference for v in s.md.modelVariables if v.causality == "output" and v.type == "Real"]

    def one_at_a_time():
        return [f.getReal([vr])[0] for vr in vrs]

    def checked():
        values = one_at_a_time()
        assert values == f.getReal(vrs)
        return values

    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    initial = checked()
    f.setReal([s.vr["front.y_start"]], [2e-3])
    disturbed = checked()
    assert disturbed != initial
    assert disturbed[vrs.index(s.vr["front.y"])] == 2e-3
    f.exitInitializationMode()
    assert checked() == disturbed
    f.doStep(0.0, 0.5)
    stepped = checked()
    assert stepped != disturbed
    state = f.getFMUstate()
    f.doStep(0.5, 0.5)
    later = checked()
    f.setFMUstate(state)
    assert checked() == stepped
    f.setReal([s.vr["mu"]], [0.2])
    tuned = checked()
    # The creep forces saturate at mu N: a new mu changes them at once; the state is the same.
    creep = vrs.index(s.vr["front.left.F_y"])
    assert tuned[creep] != stepped[creep]
    assert tuned[vrs.index(s.vr["front.y"])] == stepped[vrs.index(s.vr["front.y"])]
    restored = f.deSerializeFMUstate(f.serializeFMUstate(state))
    f.setFMUstate(restored)
    assert checked() == stepped
    f.doStep(0.5, 0.5)
    assert checked() == later
    f.freeFMUstate(restored)
    f.freeFMUstate(state)
    s.close()


def test_damaged_serialized_states_are_rejected(model):
    s = Slave(model).start()
    s.fmu.doStep(0.0, 0.1)
    state = s.fmu.getFMUstate()
    data = s.fmu.serializeFMUstate(state)
    rng = random.Random(7)
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0x10
    damaged = {
        "truncated": data[:-1],
        "truncated header": data[:10],
        "empty": b"",
        "random": bytes(rng.randrange(256) for _ in range(len(data))),
        "flipped bit": bytes(flipped),
        "extended": data + b"\0",
    }
    for what, blob in damaged.items():
        before = len(s.messages)
        with pytest.raises(FMICallException) as e:
            s.fmu.deSerializeFMUstate(blob)
        assert e.value.status == ERROR, what
        assert any("fmi2DeSerializeFMUstate" in m for _, _, m in s.messages[before:]), what
    # The instance is unharmed.
    s.fmu.setFMUstate(state)
    s.fmu.doStep(0.1, 0.1)
    s.fmu.freeFMUstate(state)
    s.close()


def expect_error(s, call, *args, fragment=None):
    before = len(s.messages)
    with pytest.raises(FMICallException) as e:
        getattr(s.fmu, call)(*args)
    assert e.value.status == ERROR, call
    logged = [m for _, _, m in s.messages[before:]]
    assert logged, f"{call} logged nothing"
    if fragment:
        assert any(fragment in m for m in logged), (call, logged)


def test_illegal_call_sequences_are_errors(model):
    s = Slave(model)
    vr = s.vr
    # In the instantiated state.
    expect_error(s, "doStep", 0.0, 0.1, fragment="fmi2DoStep is not allowed in state Instantiated")
    expect_error(s, "exitInitializationMode", fragment="fmi2ExitInitializationMode is not allowed")
    expect_error(s, "terminate", fragment="fmi2Terminate is not allowed in state Instantiated")
    expect_error(s, "getReal", [vr["front.y"]], fragment="fmi2GetReal is not allowed in state Instantiated")
    expect_error(s, "setReal", [vr["front.y"]], [1.0], fragment="'front.y' is an output")
    s.fmu.setupExperiment(startTime=0.0, stopTime=1.0)
    s.fmu.enterInitializationMode()
    # In initialization mode.
    expect_error(s, "setupExperiment", None, 0.0, fragment="fmi2SetupExperiment is not allowed in state InitializationMode")
    expect_error(s, "enterInitializationMode", fragment="not allowed in state InitializationMode")
    expect_error(s, "doStep", 0.0, 0.1, fragment="InitializationMode")
    s.fmu.exitInitializationMode()
    # In stepComplete: fixed parameters are frozen, outputs never settable.
    expect_error(s, "setReal", [vr["k1"]], [1e6], fragment="'k1' (Parameter Fixed) cannot be set in state StepComplete")
    expect_error(s, "setBoolean", [vr["contact_forces"]], [False], fragment="cannot be set in state StepComplete")
    expect_error(s, "setString", [vr["contact_table"]], ["x"], fragment="cannot be set in state StepComplete")
    expect_error(s, "exitInitializationMode", fragment="StepComplete")
    expect_error(s, "doStep", 0.5, 0.1, fragment="is not the FMU's current time")
    expect_error(s, "doStep", 0.0, 0.0, fragment="communication step size 0")
    expect_error(s, "doStep", 0.0, -0.1, fragment="communication step size -0.1")
    expect_error(s, "doStep", 0.0, 2.0, fragment="passes the stop time")
    s.set(real={"mu": 0.2})  # tunable: allowed
    assert s.real("mu") == 0.2
    s.fmu.doStep(0.0, 0.5)
    s.fmu.terminate()
    # Terminated.
    expect_error(s, "doStep", 0.5, 0.1, fragment="not allowed in state Terminated")
    expect_error(s, "setReal", [vr["V"]], [100.0], fragment="cannot be set in state Terminated")
    expect_error(s, "terminate", fragment="Terminated")
    assert s.real("front.y") != 0.0  # outputs remain readable
    # Reset returns to the instantiated state with the start values.
    s.fmu.reset()
    expect_error(s, "doStep", 0.0, 0.1, fragment="Instantiated")
    s.start()
    assert s.real("mu") == 0.15
    s.close()


def test_unsupported_calls_are_errors_not_crashes(model):
    s = Slave(model).start()
    expect_error(s, "cancelStep", fragment="fmi2CancelStep")
    expect_error(s, "getRealOutputDerivatives", [s.vr["front.y"]], [1], fragment="not provided")
    expect_error(s, "getDirectionalDerivative", [s.vr["front.y"]], [s.vr["V"]], [1.0], fragment="not provided")
    expect_error(s, "setRealInputDerivatives", [s.vr["V"]], [2], [1.0], fragment="only first derivatives")
    expect_error(s, "setRealInputDerivatives", [s.vr["front.y"]], [1], [1.0], fragment="is not an input")
    expect_error(s, "setDebugLogging", True, ["noSuchCategory"], fragment="unknown log category")
    s.close()


def test_unknown_value_references_are_errors(model):
    s = Slave(model).start()
    expect_error(s, "getReal", [99999], fragment="no Real variable with value reference 99999")
    expect_error(s, "setReal", [99999], [1.0], fragment="value reference 99999")
    expect_error(s, "getBoolean", [77], fragment="no Boolean variable")
    expect_error(s, "getInteger", [77], fragment="no Integer variable")
    expect_error(s, "getString", [5], fragment="no String variable")
    s.close()


def test_non_finite_and_out_of_range_inputs_are_rejected(model):
    s = Slave(model)
    for bad in [math.nan, math.inf, -math.inf]:
        expect_error(s, "setReal", [s.vr["k3"]], [bad], fragment="k3 = ")
        expect_error(s, "setReal", [s.vr["front.y_start"]], [bad], fragment="not finite")
    expect_error(s, "setReal", [s.vr["m_w"]], [-1.0], fragment="m_w = -1 must be > 0")
    expect_error(s, "setReal", [s.vr["rel_tol"]], [0.0], fragment="rel_tol = 0 must be > 0")
    # All-or-nothing: a bad value in a batch leaves the good ones unset too.
    expect_error(s, "setReal", [s.vr["V"], s.vr["k1"]], [100.0, math.nan])
    s.start()
    assert s.real("V") == 135.0 and s.real("k1") == 1823e3
    for bad in [math.nan, math.inf, 0.0, -10.0]:
        expect_error(s, "setReal", [s.vr["V"]], [bad], fragment="V = ")
    expect_error(s, "setRealInputDerivatives", [s.vr["V"]], [1], [math.nan], fragment="not finite")
    assert s.real("V") == 135.0
    s.fmu.doStep(0.0, 0.01)
    s.close()


def test_a_string_that_is_not_utf8_is_refused_by_the_variables_name(model):
    # FMI 2.0's strings are UTF-8; FMPy's setString encodes, so the bytes go in directly.
    from fmpy.fmi2 import fmi2String, fmi2ValueReference
    s = Slave(model)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(string={"initial_state": "quasi-static"})
    vrs = (fmi2ValueReference * 2)(s.vr["contact_table"], s.vr["initial_state"])
    values = (fmi2String * 2)(b"", b"sp\xe9c")
    with pytest.raises(FMICallException) as e:
        s.fmu.fmi2SetString(s.fmu.component, vrs, 2, values)
    assert e.value.status == ERROR
    assert s.errors()[-1] == ("fmi2SetString: initial_state = \"sp\\xe9c\" is not UTF-8, as FMI's "
                              "strings must be: byte 3 (0xe9) is not valid"), s.errors()
    # Nothing of the call is written, the good value before the bad one neither.
    assert s.fmu.getString([s.vr["initial_state"], s.vr["contact_table"]]) == [b"quasi-static", b""]
    s.close()


def test_setup_experiment_tolerance_sets_rel_tol(model):
    s = Slave(model)
    s.fmu.setupExperiment(tolerance=1e-8, startTime=0.0)
    s.fmu.enterInitializationMode()
    assert s.real("rel_tol") == 1e-8
    s.fmu.exitInitializationMode()
    s.close()


def test_input_derivative_is_applied_within_the_step(model):
    s = Slave(model).start()
    s.fmu.setRealInputDerivatives([s.vr["V"]], [1], [-2.0])
    s.fmu.doStep(0.0, 0.5)
    assert s.real("V_actual") == pytest.approx(134.0, abs=1e-12)
    # Without a new derivative the next step holds V.
    s.fmu.doStep(0.5, 0.5)
    assert s.real("V_actual") == 135.0
    s.close()


def write_table(path, rows):
    path.write_text("#\n\"y\"\n" + "\n".join(rows) + "\n")


def test_missing_or_malformed_contact_table_fails_initialization(model, tmp_path):
    s = Slave(model)
    s.set(string={"contact_table": str(tmp_path / "missing.dat")})
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, "exitInitializationMode", fragment="missing.dat: cannot be read")
    s.close()
    bad = tmp_path / "bad.dat"
    write_table(bad, ["0 1 2 3"])
    s = Slave(model)
    s.set(string={"contact_table": str(bad)})
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, "exitInitializationMode", fragment="bad.dat: line 3: has 4 columns, expected 13")
    expect_error(s, "doStep", 0.0, 0.1)
    s.close()
    # A device would be read until memory ran out (the process killed), a directory or
    # a pipe is no table: refused, and the instance lives on.
    for path, what in [("/dev/zero", "a device, pipe or socket"), (str(tmp_path), "a directory")]:
        s = Slave(model)
        s.set(string={"contact_table": path})
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        expect_error(s, "exitInitializationMode", fragment=f"{path}: cannot be read: it is {what}, not a regular file")
        s.close()


def test_a_relative_contact_table_is_the_working_directorys_and_named_in_full(model, tmp_path, monkeypatch):
    # Masters differ in their working directory, so the log and the messages name the
    # file that a relative contact_table meant.
    first, second = tmp_path / "first", tmp_path / "second"
    for folder in (first, second):
        (folder / "tables").mkdir(parents=True)
    (first / "tables" / "own.dat").write_bytes(PROJECT_TABLE.read_bytes())
    narrow_table(PROJECT_TABLE, second / "tables" / "own.dat", 0.002)
    monkeypatch.chdir(first)
    s = Slave(model, logging=True).start(string={"contact_table": "tables/own.dat"})
    [line] = loaded_tables(s)
    assert line.startswith(f"loaded contact table {first / 'tables' / 'own.dat'} (3401 rows"), line
    s.fmu.doStep(0.0, 0.01)
    data = s.fmu.serializeFMUstate(s.fmu.getFMUstate())
    # The same name in another directory is another file: a state of the first table is
    # refused there, whether or not this instance has the first table in memory.
    monkeypatch.chdir(second)
    expect_error(s, "deSerializeFMUstate", data, fragment="the state was computed with a different contact table")
    assert loaded_tables(s)[-1].startswith(f"loaded contact table {second / 'tables' / 'own.dat'} (401 rows")
    s.close()
    s = Slave(model)
    s.set(string={"contact_table": "tables/missing.dat"})
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, "exitInitializationMode",
                 fragment=f"contact table {second / 'tables' / 'missing.dat'}: cannot be read")
    s.close()


def test_an_r0_that_does_not_fit_the_table_fails_initialization(model):
    # r0 = 4.25e11 m (a typing error for 0.425): fmi2ExitInitializationMode used to hang
    # in the search for the static equilibrium, walking 1e16 steps of qpen0.
    s = Slave(model)
    s.set(real={"r0": 4.25e11})
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, "exitInitializationMode",
                 fragment="static equilibrium: with r0 = 425000000000 m the wheels reach the rails only")
    expect_error(s, "doStep", 0.0, 0.1)
    s.close()


def narrow_table(source, path, half_width):
    kept = []
    for line in source.read_text().splitlines():
        fields = line.split()
        try:
            y = float(fields[0])
        except (ValueError, IndexError):
            kept.append(line)
            continue
        if abs(y) <= half_width + 1e-12:
            kept.append(line)
    path.write_text("\n".join(kept) + "\n")


def test_derailment_returns_discard_and_terminates(model, tmp_path):
    table = tmp_path / "narrow.dat"
    narrow_table(PROJECT_TABLE, table, 0.002)  # flange hunting at 135 m/s reaches 6.5 mm
    s = Slave(model)
    s.start(string={"contact_table": str(table)})
    t, h = 0.0, 0.01
    with pytest.raises(FMICallException) as e:
        while t < 25:
            s.fmu.doStep(t, h)
            t += h
    assert e.value.status == DISCARD
    assert s.fmu.getBooleanStatus(3) is True or s.fmu.getBooleanStatus(3) == 1  # fmi2Terminated
    last = s.fmu.getRealStatus(2)
    assert t <= last < t + h, (t, last)
    discard = [m for st, c, m in s.messages if st == DISCARD]
    assert discard and "left the contact table" in discard[0] and "derailment at t = " in discard[0]
    assert "wheel" in discard[0]
    assert abs(max(abs(v) for v in s.real("front.y", "rear.y"))) <= 0.002 + 1e-11
    expect_error(s, "doStep", t, h, fragment="StepFailed")
    s.fmu.terminate()
    s.close()


def run_steps(s, count, h=0.01, t0=0.0):
    out = []
    for k in range(count):
        s.fmu.doStep(t0 + k * h, h)
        out.append(s.real(*LATERAL))
    return out


def test_instances_are_independent_interleaved_and_across_threads(model):
    alone = Slave(model, name="alone").start()
    reference = run_steps(alone, 150)
    alone.close()
    a = Slave(model, name="a").start()
    b = Slave(model, name="b").start(real={"V": 40.0})
    c = Slave(model, name="c").start()
    got_a, got_c = [], []
    for k in range(150):
        for s, sink in [(a, got_a), (b, None), (c, got_c)]:
            s.fmu.doStep(k * 0.01, 0.01)
            if sink is not None:
                sink.append(s.real(*LATERAL))
    assert got_a == reference and got_c == reference
    for s in (a, b, c):
        s.close()
    results = {}

    def worker(name):
        s = Slave(model, name=name).start()
        results[name] = run_steps(s, 150)
        s.close()

    threads = [threading.Thread(target=worker, args=(f"t{i}",)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert results["t0"] == reference and results["t1"] == reference


def test_logging_honours_set_debug_logging(model):
    quiet = Slave(model, logging=False).start()
    assert not [m for st, c, m in quiet.messages if c == "logEvents"], "events are debug logging"
    quiet.close()
    loud = Slave(model, logging=True)
    loud.fmu.setDebugLogging(True, ["logAll"])
    loud.start()
    loud.fmu.doStep(0.0, 0.01)
    categories = {c for _, c, _ in loud.messages}
    assert "logEvents" in categories and "logAll" in categories
    assert any("fmi2DoStep(currentCommunicationPoint = 0" in m for _, _, m in loud.messages)
    loud.fmu.setDebugLogging(False, ["logStatusError"])
    before = len(loud.messages)
    with pytest.raises(FMICallException):
        loud.fmu.doStep(5.0, 0.01)
    added = loud.messages[before:]
    assert not [m for _, c, m in added if c == "logStatusError"], "logStatusError switched off"
    assert any(c == "logAll" for _, c, _ in added), "logAll still on"
    loud.close()


def test_a_logging_call_naming_an_unknown_category_switches_nothing(model):
    # Found by the random call sequences (test_random_calls.py): the names were applied
    # one by one, so logStatusError went off before the unknown name was refused, and
    # that refusal, an error itself, was never heard.
    s = Slave(model, logging=False)
    before = len(s.messages)
    with pytest.raises(FMICallException) as e:
        s.fmu.setDebugLogging(False, ["logStatusError", "noSuchCategory"])
    assert e.value.status == ERROR
    refusal = [m for _, c, m in s.messages[before:] if c == "logStatusError"]
    assert refusal and "unknown log category 'noSuchCategory'" in refusal[0], s.messages[before:]
    assert "no category was switched" in refusal[0]
    expect_error(s, "doStep", 0.0, 0.1, fragment="fmi2DoStep is not allowed in state Instantiated")
    s.close()


def test_logging_on_leaves_the_trace_of_every_call_off_until_asked(model):
    # loggingOn at fmi2Instantiate switches on every category but logAll: a master that
    # always instantiates with logging on (libcosim) gets no line per fmi2DoStep.
    loud = Slave(model, logging=True).start()
    loud.fmu.doStep(0.0, 0.01)
    categories = {c for _, c, _ in loud.messages}
    assert "logEvents" in categories, categories
    assert "logAll" not in categories, "the call trace is on without being asked for"
    # No names means every category (FMI 2.0, fmi2SetDebugLogging), the trace included.
    loud.fmu.setDebugLogging(True, [])
    loud.fmu.doStep(0.01, 0.01)
    assert any(c == "logAll" and "fmi2DoStep(currentCommunicationPoint = 0.01" in m
               for _, c, m in loud.messages)
    loud.close()


def sha256(path):
    import hashlib
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def loaded_tables(s):
    return [m for _, c, m in s.messages if c == "logEvents" and m.startswith("loaded contact table")]


def test_initialization_logs_the_tables_sha256(model):
    s = Slave(model, logging=True).start()
    [line] = loaded_tables(s)
    assert f"SHA-256 {sha256(PROJECT_TABLE)}" in line, line
    s.close()


def test_reset_reads_a_changed_contact_table_again(model, tmp_path):
    table = tmp_path / "table.dat"
    table.write_bytes(PROJECT_TABLE.read_bytes())
    s = Slave(model, logging=True).start(string={"contact_table": str(table)})
    s.fmu.doStep(0.0, 0.01)
    first = sha256(table)
    assert f"SHA-256 {first}" in loaded_tables(s)[-1]
    # The file changes on disk (narrowed to ±2 mm); after fmi2Reset the FMU must use it.
    narrow_table(PROJECT_TABLE, table, 0.002)
    assert sha256(table) != first
    s.fmu.reset()
    s.start(string={"contact_table": str(table)})
    line = loaded_tables(s)[-1]
    assert f"SHA-256 {sha256(table)}" in line and "401 rows" in line, line
    # ... and it is the narrow table that is simulated: the flange hunting leaves it.
    with pytest.raises(FMICallException) as e:
        for k in range(2500):
            s.fmu.doStep(k * 0.01, 0.01)
    assert e.value.status == DISCARD
    s.close()


STATIC_WHEEL_LOAD = 66602.3  # N: half the static wheelset load of the default parameters


def test_large_disturbance_warns_under_the_spec_rule_and_starts_loaded_quasi_statically(model):
    wheels = ["front.left.N_z", "front.right.N_z"]
    spec = Slave(model).start(real={"front.y_start": 5e-3})
    warnings = [m for st, _, m in spec.messages if st == WARNING]
    assert any("front left wheel starts with a vertical normal force" in m and "times its static load" in m
               for m in warnings), spec.messages
    left, right = spec.real(*wheels)
    assert left > 10 * STATIC_WHEEL_LOAD and right == 0.0, (left, right)
    spec.close()
    quasi = Slave(model).start(real={"front.y_start": 5e-3}, string={"initial_state": "quasi-static"})
    assert not [m for st, _, m in quasi.messages if st >= WARNING], quasi.messages
    assert quasi.real("front.y") == 5e-3
    loads = quasi.real(*wheels)
    # Both wheels carry the static wheelset load between them, within the few per cent
    # that the primary springs and the creep forces' vertical share take.
    assert all(0.8 * STATIC_WHEEL_LOAD < n < 1.2 * STATIC_WHEEL_LOAD for n in loads), loads
    assert abs(sum(loads) / (2 * STATIC_WHEEL_LOAD) - 1) < 0.02, loads
    quasi.fmu.doStep(0.0, 0.1)
    quasi.close()
    bad = Slave(model)
    expect_error(bad, "setString", [bad.vr["initial_state"]], ["centred"],
                 fragment="initial_state = 'centred' is not one of spec, quasi-static, curving")
    bad.close()


def test_speed_reaching_zero_within_a_step_is_discard_with_the_last_successful_time(model):
    # A ramp: 10 m/s falling at 4 m/s² reaches 0 at t = 2.5 s.
    s = Slave(model).start(real={"V": 10.0, "ramp_acceleration": -4.0, "front.y_start": 1e-4})
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(0.0, 5.0)
    assert e.value.status == DISCARD
    last = s.fmu.getRealStatus(2)
    assert 2.0 < last < 2.5, last
    assert s.fmu.getBooleanStatus(3)
    discard = [m for st, _, m in s.messages if st == DISCARD]
    assert discard and "reaches 0 m/s at t = 2.5 s" in discard[0], discard
    assert 0.0 < s.real("V_actual") < 2.0
    assert all(math.isfinite(v) for v in s.real(*LATERAL))
    s.fmu.terminate()
    s.close()
    # An input derivative: 1 m/s falling at 2 m/s² reaches 0 at t = 0.5 s.
    s = Slave(model).start(real={"V": 1.0, "front.y_start": 1e-4})
    s.fmu.setRealInputDerivatives([s.vr["V"]], [1], [-2.0])
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(0.0, 1.0)
    assert e.value.status == DISCARD
    assert 0.0 < s.fmu.getRealStatus(2) < 0.5
    assert any("reaches 0 m/s at t = 0.5 s" in m for st, _, m in s.messages if st == DISCARD)
    s.close()


def test_tiny_speed_warns_and_the_step_budget_bounds_a_step(model):
    import time
    s = Slave(model)
    s.fmu.setupExperiment(startTime=0.0)
    s.set(real={"V": 1e-6})
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()  # Warning, not an error
    assert any("below the model's valid range (V >= 1 m/s)" in m for st, _, m in s.messages if st == WARNING)
    assert s.fmu.getInteger([s.vr["max_internal_steps"]]) == [500000]
    s.fmu.setInteger([s.vr["max_internal_steps"]], [2000])  # tunable
    started = time.perf_counter()
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(0.0, 0.01)
    elapsed = time.perf_counter() - started
    assert e.value.status == DISCARD
    accepted = s.fmu.getInteger([s.vr["accepted_steps"]])[0]
    assert accepted == 2000, accepted
    last = s.fmu.getRealStatus(2)
    assert 0.0 < last < 0.01
    assert not s.fmu.getBooleanStatus(3), "a spent budget does not end the run"
    discard = [m for st, _, m in s.messages if st == DISCARD]
    assert discard and "2000 internal steps from t = 0 s" in discard[0] and "max_internal_steps" in discard[0]
    print(f"V = 1e-6 m/s: 2000 steps reached t = {last:.3e} s in {elapsed:.3f} s")
    # Restoring a state taken before the failed step is how a master goes on.
    expect_error(s, "doStep", last, 0.01, fragment="StepFailed")
    s.close()
    bad = Slave(model)
    expect_error(bad, "setInteger", [bad.vr["max_internal_steps"]], [0], fragment="max_internal_steps = 0 must be >= 1")
    expect_error(bad, "setInteger", [bad.vr["accepted_steps"]], [1], fragment="is an output")
    bad.close()


def test_main_command_plots_and_writes_the_csv_at_1_ms_as_bogie_simulate(fmu_path, tmp_path):
    """The main command's defaults and options are `bogie simulate`'s: rows every 1 ms,
    --t-end, --set, --disturb, --table; --stop-time and --start are the same options."""
    out, plot = tmp_path / "run.csv", tmp_path / "run.png"
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
                          "--t-end", "0.5", "--out", str(out), "--plot", str(plot)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "plot of 501 samples every 0.001 s" in run.stdout, run.stdout
    rows = read_engine_csv(out)
    assert len(rows["time"]) == 501
    # The speed's column is named as in `bogie simulate`'s CSV, not by the FMU's output.
    assert "V_actual" not in rows and np.all(rows["V"] == 135.0), list(rows)
    assert np.allclose(np.diff(rows["time"]), 0.001, atol=1e-12)
    assert plot.stat().st_size > 10_000
    coarse = tmp_path / "coarse.csv"
    old_names = subprocess.run([sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
                                "--stop-time", "0.5", "--output-interval", "0.01", "--start", "k1=1.9e6",
                                "--out", str(coarse), "--plot", str(plot)], capture_output=True, text=True)
    new_names = subprocess.run([sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
                                "--t-end", "0.5", "--output-interval", "0.01", "--set", "k1=1.9e6",
                                "--table", str(PROJECT_TABLE), "--out", str(out), "--plot", str(plot)],
                               capture_output=True, text=True)
    assert old_names.returncode == 0 and new_names.returncode == 0, old_names.stderr + new_names.stderr
    assert coarse.read_bytes() == out.read_bytes()
    assert len(read_engine_csv(out)["time"]) == 51
    # --disturb replaces the default disturbance, as the command line's does.
    disturbed = subprocess.run([sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
                                "--t-end", "0.01", "--disturb", "rear.psi=1e-4", "--out", str(out),
                                "--plot", str(plot)], capture_output=True, text=True)
    assert disturbed.returncode == 0, disturbed.stderr
    first = read_engine_csv(out)
    assert first["front.y"][0] == 0.0 and first["rear.psi"][0] == 1e-4
    for options, message in [(["--disturb", "rear.x=1"], "--disturb 'rear.x=1' is not BODY.COORD=VALUE"),
                             (["--set", "k7=1"], "the FMU has no variable 'k7' (did you mean k1, k2, k3, k4, k5, k6?)")]:
        bad = subprocess.run([sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
                              "--out", str(out), *options], capture_output=True, text=True)
        assert bad.returncode == REFUSED_STATUS and message in bad.stderr, bad.stderr
    bad = subprocess.run([sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
                          "--output-interval", "0.0125", "--plot-interval", "0.01", "--out", str(out)],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "is not a multiple of --plot-interval" in bad.stderr, bad.stderr


def test_main_command_names_what_the_fmu_refused_and_a_run_that_falls_short(fmu_path, tmp_path):
    out, plot = tmp_path / "run.csv", tmp_path / "run.png"
    command = [sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
               "--out", str(out), "--plot", str(plot)]
    # A value the FMU refuses: its own message, not FMPy's traceback.
    bad = subprocess.run(command + ["--speed", "-100"], capture_output=True, text=True)
    assert bad.returncode == REFUSED_STATUS, bad.stderr
    assert "simulate: error: fmi2SetReal: V = -100 must be > 0 m/s" in bad.stderr, bad.stderr
    assert "Traceback" not in bad.stderr, bad.stderr
    # The same in exponent form, which argparse alone took for an option.
    bad = subprocess.run(command + ["--speed", "-1e2"], capture_output=True, text=True)
    assert bad.returncode == REFUSED_STATUS, bad.stderr
    assert "simulate: error: fmi2SetReal: V = -100 must be > 0 m/s" in bad.stderr, bad.stderr
    # A wheel leaving the table: FMPy ends the run quietly, which exited 0 before. The
    # files keep the motion up to there; the status and the last line say it fell short.
    short = subprocess.run(command + ["--set", "front.y_start=0.012", "--t-end", "2"],
                           capture_output=True, text=True)
    assert short.returncode == 1, short.stderr
    assert "simulate: error: the run ended at t = 0.00309633 s, before the end time 2 s" in short.stderr, \
        short.stderr
    assert "front left wheel left the contact table" in short.stderr.splitlines()[-1], short.stderr
    rows = read_engine_csv(out)
    assert 0.003 < rows["time"][-1] < 0.0032


@pytest.mark.parametrize("options, message", [
    (["--t-end", "1e9"], "simulate: error: --t-end 1e+09 s at --plot-interval 0.001 s: 1e+12 samples of "),
    (["--t-end", "1e308"], "more than 1e308 samples, more than any memory holds"),
    (["--out", "/proc/no/run.csv"], "simulate: error: cannot write /proc/no/run.csv: "),
    (["--plot", "/proc/no/run.png"], "simulate: error: cannot write /proc/no/run.png: "),
])
def test_main_command_refuses_a_run_whose_samples_or_files_cannot_be_kept(fmu_path, tmp_path, options, message):
    """Before the run, not after it: FMPy keeps every sample in memory until the end
    (--t-end 1e308 grew by 50 MB/s until the process was killed), and the CSV and
    the plot are written after it (an unwritable --out was a traceback after the run)."""
    command = [sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu_path),
               "--out", str(tmp_path / "run.csv"), "--plot", str(tmp_path / "run.png"), *options]
    bad = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert bad.returncode == REFUSED_STATUS, bad.stderr
    assert message in bad.stderr and "Traceback" not in bad.stderr, bad.stderr
    assert "integrator:" not in bad.stdout, "the run started"
    assert not list(tmp_path.iterdir()), "the check left a file behind"


def test_main_command_names_an_fmu_it_cannot_run(fmu_path, tmp_path):
    """A file that is no FMU, or an FMU without this platform's binary, is named before
    FMPy loads it (the first ended in zipfile's BadZipFile traceback)."""
    not_a_zip = tmp_path / "notes.fmu"
    not_a_zip.write_text("not a zip\n")
    no_binary = tmp_path / "no_binary.fmu"
    with zipfile.ZipFile(fmu_path) as source, zipfile.ZipFile(no_binary, "w") as copy:
        for item in source.infolist():
            if not item.filename.startswith("binaries/"):
                copy.writestr(item, source.read(item))
    for fmu, message in [
        (not_a_zip, f"simulate: error: {not_a_zip} cannot be read (BadZipFile: File is not a zip file)"),
        (no_binary, f"simulate: error: {no_binary} has no binaries/{fmpy.platform}/CooperriderBogie"),
        (tmp_path, f"simulate: error: {tmp_path} is not a file"),
    ]:
        out = tmp_path / "out"
        bad = subprocess.run([sys.executable, "-m", "cooperrider_bogie.simulate", "--fmu", str(fmu),
                              "--out", str(out / "run.csv"), "--plot", str(out / "run.png")],
                             capture_output=True, text=True, timeout=60)
        assert bad.returncode == REFUSED_STATUS, bad.stderr
        assert message in bad.stderr and "Traceback" not in bad.stderr, bad.stderr
        assert not out.exists()


def test_messages_show_extreme_figures_in_exponent_form(model):
    # A car body 1e300 m to the side pulls the frame off the track within 1e-76 s: the
    # times of the discard are tiny, and printed as such, not as 77 zeros and digits.
    s = Slave(model).start()
    s.fmu.setReal([s.vr["car_body.y"]], [1e300])
    with pytest.raises(FMICallException) as e:
        s.fmu.doStep(0.0, 0.01)
    assert e.value.status == DISCARD
    message = [m for st, c, m in s.messages if st == DISCARD][0]
    time = message.split("derailment at t = ")[1].split(" s:")[0]
    assert "e-" in time and 0 < float(time) < 1e-70, message
    assert "0.000000" not in message, message
    s.close()
    s = Slave(model).start()
    expect_error(s, "doStep", 0.0, -1e300, fragment="communication step size -1e300 must be finite and > 0")
    s.close()
    s = Slave(model)
    expect_error(s, "setupExperiment", -1e300, 0.0,
                 fragment="fmi2SetupExperiment: tolerance -1e300 must be finite and > 0")
    expect_error(s, "setupExperiment", None, 1e300, 1e299,
                 fragment="fmi2SetupExperiment: stop time 1e299 must be finite and not before the start time 1e300")
    s.fmu.setupExperiment(startTime=0.0)
    s.set(real={"V": 3e-77, "g": 1e300})
    s.fmu.enterInitializationMode()
    expect_error(s, "exitInitializationMode",
                 fragment="no wheelset height carries the static load 1.357845e304 N (searched down to z = -")
    assert any(m.startswith("fmi2SetReal: speed V = 3e-77 m/s is below") for _, _, m in s.messages), s.messages
    assert not [m for _, _, m in s.messages if "0000000000000000000" in m], s.messages
    s.close()


def test_max_step_bounds_the_internal_steps(model):
    s = Slave(model).start(real={"max_step": 1e-4, "V": 40.0, "front.y_start": 1e-4})
    s.fmu.doStep(0.0, 0.05)
    accepted = s.fmu.getInteger([s.vr["accepted_steps"]])[0]
    # 0.05 s in steps of at most 1e-4 s: at least 500 (without the limit: about 35).
    assert accepted >= 500, accepted
    s.close()
    free = Slave(model).start(real={"V": 40.0, "front.y_start": 1e-4})
    free.fmu.doStep(0.0, 0.05)
    assert free.fmu.getInteger([free.vr["accepted_steps"]])[0] < 250
    free.close()


def test_fmu_state_carries_the_initial_state_rule_and_the_step_budget(model):
    s = Slave(model)
    s.set(string={"initial_state": "quasi-static"})
    s.fmu.setInteger([s.vr["max_internal_steps"]], [12345])
    s.start(real={"front.y_start": 4e-3})
    s.fmu.doStep(0.0, 0.2)
    data = s.fmu.serializeFMUstate(s.fmu.getFMUstate())
    other = Slave(model, name="other").start()  # the start values: spec rule, 500000
    other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(data))
    assert other.fmu.getString([other.vr["initial_state"]]) == [b"quasi-static"]
    assert other.fmu.getInteger([other.vr["max_internal_steps"]]) == [12345]
    s.fmu.doStep(0.2, 0.1)
    other.fmu.doStep(0.2, 0.1)
    assert all_outputs(s) == all_outputs(other)
    s.close()
    other.close()


def test_without_contact_the_held_wheelset_is_an_undamped_oscillator(model):
    # The spec's component check through the FMU: rear wheelset and frame held, no
    # contact forces; the front wheelset on its primary lateral springs (2 k1) keeps its
    # energy, so sqrt(y² + (ẏ/ω)²) stays at the 1e-4 m it started with.
    s = Slave(model).start(real={"front.y_start": 1e-4},
                           boolean={"contact_forces": False, "fix_rear": True, "fix_frame": True})
    k1, m_w = s.real("k1", "m_w")
    omega = math.sqrt(2 * k1 / m_w)
    worst = 0.0
    for k in range(200):
        s.fmu.doStep(k * 0.01, 0.01)
        y, v = s.real("front.y", "front.y_dot")
        worst = max(worst, abs(math.hypot(y, v / omega) / 1e-4 - 1))
        assert s.real("rear.y", "frame.y") == [0.0, 0.0]
    assert s.real("front.left.N_z") == 0.0
    # The engine's own test measures 3e-5 of drift in 95 periods; 2 s here are 19.
    assert worst < 1e-4, worst
    s.close()


@pytest.mark.parametrize("method", ["tsit5", "ros34pw2"])
def test_each_integration_method_runs_replays_and_serializes(model, method):
    # The parameter reaches the engine: the work counters differ from DOPRI5's, and the
    # motion is the same to the methods' accuracy (hunting of millimetres).
    default = Slave(model, name="dopri5").start()
    default.fmu.doStep(0.0, 0.5)
    s = Slave(model).start(string={"integration_method": method})
    assert s.fmu.getString([s.vr["integration_method"]]) == [method.encode()]
    s.fmu.doStep(0.0, 0.5)
    counters = ["accepted_steps", "rhs_evaluations"]
    assert s.fmu.getInteger([s.vr[n] for n in counters]) != default.fmu.getInteger(
        [default.vr[n] for n in counters])
    y, y_default = s.real(*LATERAL), default.real(*LATERAL)
    assert max(abs(a - b) for a, b in zip(y, y_default)) < 1e-5
    assert abs(y[0]) > 1e-3
    # An FMU state of this method replays bit for bit, in place and serialized into an
    # instance that started with the default method.
    state = s.fmu.getFMUstate()
    s.fmu.doStep(0.5, 0.25)
    first = all_outputs(s)
    s.fmu.setFMUstate(state)
    s.fmu.doStep(0.5, 0.25)
    assert all_outputs(s) == first
    data = s.fmu.serializeFMUstate(state)
    other = Slave(model, name="other").start()
    restored = other.fmu.deSerializeFMUstate(data)
    other.fmu.setFMUstate(restored)
    assert other.fmu.getString([other.vr["integration_method"]]) == [method.encode()]
    other.fmu.doStep(0.5, 0.25)
    assert all_outputs(other) == first
    assert other.fmu.serializeFMUstate(restored) == data
    for slave in (s, other, default):
        slave.close()


def test_an_unknown_integration_method_is_an_error(model):
    bad = Slave(model)
    expect_error(bad, "setString", [bad.vr["integration_method"]], ["ode45"],
                 fragment="integration_method = 'ode45' is not one of dopri5, tsit5, ros34pw2")
    bad.close()


CAR_BODY_INPUTS = ["car_body.y", "car_body.y_dot", "car_body.z", "car_body.z_dot",
                   "car_body.psi", "car_body.psi_dot", "car_body.phi", "car_body.phi_dot"]
CAR_BODY_LOADS = ["car_body.F_y", "car_body.F_z", "car_body.M_z", "car_body.M_x"]


def test_car_body_inputs_left_at_zero_change_nothing(model):
    # The spec's fixed car body: the inputs at their start value 0, or set to 0, give
    # every output bit for bit.
    alone = Slave(model, name="alone").start()
    zeroed = Slave(model, name="zeroed").start()
    for k in range(5):
        zeroed.fmu.setReal([zeroed.vr[n] for n in CAR_BODY_INPUTS], [0.0] * 8)
        alone.fmu.doStep(0.1 * k, 0.1)
        zeroed.fmu.doStep(0.1 * k, 0.1)
    assert all_outputs(alone) == all_outputs(zeroed)
    # The loads on the car body are those of the secondary suspension on the frame's
    # own motion: the lateral one is −(A9 + DL) with A9 = 2 k4 (h2 q12 − q9).
    k4, h2, d_2 = alone.real("k4", "h2", "D2")
    q9, q12, q9d, q12d = alone.real("frame.y", "frame.phi", "frame.y_dot", "frame.phi_dot")
    f_y = alone.real("car_body.F_y")
    expected = -(2 * k4 * (h2 * q12 - q9) + 2 * d_2 * (h2 * q12d - q9d))
    assert abs(f_y - expected) <= 1e-9 * max(1.0, abs(expected)) and abs(f_y) > 1.0
    alone.close()
    zeroed.close()


def sway(t):
    """A car body swaying 2 mm at 1.5 Hz: lateral displacement and velocity."""
    w = 2 * math.pi * 1.5
    return 2e-3 * math.sin(w * t), 2e-3 * w * math.cos(w * t)


def run_swaying(model, step, derivatives, t_end=0.9, name="sway"):
    s = Slave(model, name=name).start(real={"V": 40.0})
    vrs = [s.vr["car_body.y"], s.vr["car_body.y_dot"]]
    w = 2 * math.pi * 1.5
    n = round(t_end / step)
    for k in range(n):
        t = k * step
        y, v = sway(t)
        s.fmu.setReal(vrs, [y, v])
        if derivatives:
            s.fmu.setRealInputDerivatives(vrs, [1, 1], [v, -w * w * y])
        s.fmu.doStep(t, step)
    out = s.real("frame.y", "car_body.F_y")
    s.close()
    return out


def test_car_body_input_derivatives_act_within_a_step(model):
    # Driven at 10 ms steps, a swaying car body's motion held over each step (zero
    # order) against extrapolated by its derivatives (first order), compared with a
    # 1 ms run with derivatives: the derivatives make the coarse steps accurate
    # (measured: the frame's position 8.2e-6 against 2.4e-7 m off, the lateral load
    # 115 against 1.0 N).
    reference = run_swaying(model, 0.001, True, name="fine")
    held = run_swaying(model, 0.01, False, name="held")
    extrapolated = run_swaying(model, 0.01, True, name="extrapolated")
    assert abs(reference[0]) > 1e-4 and abs(reference[1]) > 100, reference  # it sways
    for k in range(2):
        error_held = abs(held[k] - reference[k])
        error_extrapolated = abs(extrapolated[k] - reference[k])
        assert error_extrapolated < error_held / 10, (k, error_held, error_extrapolated)


def test_bad_car_body_inputs_are_errors(model):
    s = Slave(model).start()
    expect_error(s, "setReal", [s.vr["car_body.phi"]], [float("nan")], fragment="car_body.phi = NaN is not finite")
    expect_error(s, "setRealInputDerivatives", [s.vr["car_body.z"]], [1], [float("inf")],
                 fragment="derivative of 'car_body.z' = inf is not finite")
    expect_error(s, "setRealInputDerivatives", [s.vr["car_body.F_y"]], [1], [1.0],
                 fragment="'car_body.F_y' is not an input")
    s.close()


def test_fmu_state_carries_the_car_body_inputs_and_their_derivatives(model):
    s = Slave(model).start(real={"V": 40.0})
    vrs = [s.vr["car_body.y"], s.vr["car_body.psi"]]
    s.fmu.setReal(vrs, [1e-3, -2e-4])
    s.fmu.doStep(0.0, 0.1)
    s.fmu.setRealInputDerivatives(vrs, [1, 1], [5e-3, 1e-3])
    data = s.fmu.serializeFMUstate(s.fmu.getFMUstate())
    s.fmu.doStep(0.1, 0.1)
    other = Slave(model, name="other").start(real={"V": 40.0})
    other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(data))
    assert other.fmu.getReal(vrs) == [1e-3, -2e-4]
    other.fmu.doStep(0.1, 0.1)
    assert all_outputs(other) == all_outputs(s)
    s.close()
    other.close()


def test_the_resources_are_found_under_a_path_with_spaces_and_non_ascii(fmu_path, tmp_path):
    """FMPy gives fmuResourceLocation as a percent-encoded file: URI (%20, %C3%BC): the
    table is read from the decoded path, the same run as from a plain one."""
    from fmpy import extract
    plain = extract(str(fmu_path), unzipdir=str(tmp_path / "plain"))
    odd = extract(str(fmu_path), unzipdir=str(tmp_path / "a folder ü #1"))
    runs = [simulate_fmu(d, stop_time=0.2, output=["front.y"]) for d in (plain, odd)]
    assert np.array_equal(runs[0]["front.y"], runs[1]["front.y"])
    assert abs(runs[0]["front.y"]).max() > 1e-4


def test_the_masters_tolerance_sets_both_integrator_tolerances(model):
    """fmi2SetupExperiment's tolerance is rel_tol and abs_tol alike (the published runs
    have both at 1e-6), so a master that tightens it tightens the integration; a value
    of either set afterwards wins. Before, only rel_tol followed it, and with abs_tol at
    1e-6 bounding the error of millimetre motions 1e-9 gave 1e-6's results bit for bit."""
    from conftest import Slave

    def run(tolerance=None, real=None):
        s = Slave(model, logging=True)
        try:
            f = s.fmu
            f.setupExperiment(tolerance=tolerance, startTime=0.0)
            s.set(real=real)
            f.enterInitializationMode()
            f.exitInitializationMode()
            for k in range(100):
                f.doStep(k * 2e-3, 2e-3)
            return s.real("front.y", "front.psi", "frame.y", "rear.y"), \
                s.fmu.getInteger([s.vr["accepted_steps"]])[0], s.messages
        finally:
            s.close()

    default, default_steps, _ = run()
    at_1e6, _, _ = run(1e-6)
    assert at_1e6 == default
    tight, tight_steps, messages = run(1e-8)
    assert tight != default and tight_steps > default_steps
    assert run(real={"rel_tol": 1e-8, "abs_tol": 1e-8})[0] == tight
    assert any("fmi2SetupExperiment: tolerance 1e-8 sets rel_tol and abs_tol" in m for _, _, m in messages), \
        messages
    # A start value set after the experiment's tolerance takes its place.
    mixed = run(1e-8, real={"abs_tol": 1e-6})[0]
    assert mixed == run(real={"rel_tol": 1e-8})[0] and mixed != tight
