"""The FMU as importers see it: FMPy's validator and simulate_fmu, fmutool, FMU2Slave
driven step by step, FMU states, the calling-sequence state machine and bad input."""

import csv
import math
import os
import pathlib
import random
import subprocess
import sys
import threading
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import ROOT, Slave, table_for_fmu

ERROR, DISCARD = 3, 2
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
    again = tmp_path / "again.fmu"
    subprocess.run([str(ROOT / "scripts" / "build-fmu"), "--table", str(table_for_fmu()), "--out", str(again)],
                   check=True, capture_output=True)
    assert again.read_bytes() == fmu_path.read_bytes(), "packaging is not reproducible"


def test_shipped_fmu_carries_the_project_table_and_matches_the_engine(default_fmu_path, tmp_path):
    with zipfile.ZipFile(default_fmu_path) as z:
        assert z.read("resources/rsgeo.dat") == (ROOT / "resources" / "rsgeo.dat").read_bytes()
    r = simulate_fmu(str(default_fmu_path), stop_time=2, output_interval=0.01, output=LATERAL)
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


def test_simulate_fmu_decays_at_40_m_per_s(fmu_path):
    r = simulate_fmu(str(fmu_path), stop_time=10, output_interval=0.01, start_values={"V": 40.0},
                     output=LATERAL + ["V_actual"])
    late = r["time"] >= 9
    for name in LATERAL:
        assert np.abs(r[name][late]).max() < 1e-9, name
    assert np.all(r["V_actual"] == 40.0)


def read_engine_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(v) for v in row] for row in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def test_simulate_fmu_hunts_at_135_and_matches_the_engine(fmu_path, bogie_cli, tmp_path):
    r = simulate_fmu(str(fmu_path), stop_time=25, output_interval=0.01, output=LATERAL)
    csv_path = tmp_path / "engine.csv"
    subprocess.run([str(bogie_cli), "simulate", "--table", str(table_for_fmu()), "--output-interval", "0.01",
                    "--out", str(csv_path)], check=True, capture_output=True)
    engine = read_engine_csv(csv_path)
    assert np.array_equal(engine["time"], r["time"])
    late = r["time"] >= 20
    y = r["front.y"][late]
    amplitude, offset = (y.max() - y.min()) / 2, (y.max() + y.min()) / 2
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


def lateral_after_steps(model, steps, speed=135.0):
    s = Slave(model)
    s.start(real={"V": speed})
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
    varied, t, last = lateral_after_steps(model, steps)
    single, t1, _ = lateral_after_steps(model, [t])
    assert abs(last - t) < 1e-12
    difference = np.abs(varied - single).max()
    print(f"varied vs single communication step over {t:.3f} s: {difference:.3e} m")
    assert difference < 1e-6, difference  # atol: different step sequences, same tolerance
    assert np.abs(single).max() > 1e-4, "the motion is not trivial"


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
    narrow_table(table_for_fmu(), table, 0.002)  # hunting at 135 m/s reaches 6 mm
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
