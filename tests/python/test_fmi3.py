"""The FMI 3.0 FMUs (dist/fmi3/): valid for FMPy, the FMI 2.0 FMUs' variables and
numbers bit for bit, their FMU states, the early return on derailment and the refusal of
bad calls. They share the binary of the FMI 2.0 FMUs, which exports both standards."""

import ctypes
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from conftest import PROJECT_TABLE, Slave

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3


class Slave3:
    """An FMU3Slave that records its instance's messages, with a raw fmi3DoStep that
    returns the status and the four reports instead of raising."""

    def __init__(self, model, early_return=False, name="bogie3"):
        from fmpy.fmi3 import FMU3Slave
        md, unzipdir = model
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages = []

        def log(environment, status, category, message):
            self.messages.append((status, category.decode(), message.decode(errors="replace")))

        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(logMessage=log, earlyReturnAllowed=early_return)
        # Its own function objects, free of the argument types FMPy declares.
        self.raw = ctypes.CDLL(self.fmu.dll._name)

    def start(self, real=None, string=None):
        if real:
            self.fmu.setFloat64([self.vr[n] for n in real], list(real.values()))
        if string:
            self.fmu.setString([self.vr[n] for n in string], list(string.values()))
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self

    def real(self, *names):
        return self.fmu.getFloat64([self.vr[n] for n in names])

    def step(self, t, h):
        """fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn,
        lastSuccessfulTime)."""
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        f = self.raw.fmi3DoStep
        f.restype = ctypes.c_int
        status = f(ctypes.c_void_p(self.fmu.component), ctypes.c_double(t), ctypes.c_double(h),
                   ctypes.c_bool(True), *[ctypes.byref(x) for x in flags], ctypes.byref(last))
        return (status, *[x.value for x in flags], last.value)

    def errors(self):
        return [m for s, c, m in self.messages if s >= ERROR]

    def close(self):
        self.fmu.freeInstance()


def test_fmpy_validates_the_fmi3_fmus_and_they_declare_the_fmi2_variables(fmi3_paths, fmu_path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    for name, path in fmi3_paths.items():
        assert validate_fmu(str(path)) == [], name
        fmi2_path = fmu_path.parent / f"{name}.fmu"
        md2, md3 = read_model_description(str(fmi2_path)), read_model_description(str(path))
        assert md3.fmiVersion == "3.0" and md3.guid == md2.guid
        assert len(md3.modelVariables) == len(md2.modelVariables)
        for v2, v3 in zip(md2.modelVariables, md3.modelVariables):
            assert (v3.name, v3.valueReference, v3.causality, v3.variability, v3.unit) == \
                (v2.name, v2.valueReference, v2.causality, v2.variability, v2.unit), v2.name
            assert v3.type == types[v2.type] and str(v3.start) == str(v2.start), v2.name
            assert "fmi2" not in (v3.description or ""), v3.name
        # FMI 3.0 requires value references unique over every type, and one independent
        # variable: `time`, which both FMUs declare in both standards.
        assert len({v.valueReference for v in md3.modelVariables}) == len(md3.modelVariables)
        assert [v.name for v in md3.modelVariables if v.causality == "independent"] == ["time"]
        for u2, u3 in zip(md2.outputs + md2.initialUnknowns, md3.outputs + md3.initialUnknowns):
            assert u3.variable.name == u2.variable.name
            # FMPy reads dependencies="" (depends on none) as None, as it reads no attribute.
            assert [d.name for d in u3.dependencies or []] == [d.name for d in u2.dependencies or []]
        with zipfile.ZipFile(path) as fmi3_zip, zipfile.ZipFile(fmi2_path) as fmi2_zip:
            # ... so the attribute itself: present wherever FMI 2.0's is (absent would
            # mean "depends on every input").
            root3 = ET.fromstring(fmi3_zip.read("modelDescription.xml"))
            root2 = ET.fromstring(fmi2_zip.read("modelDescription.xml"))
            declared = [u.get("dependencies") is not None
                        for u in root3.find("ModelStructure")]
            assert declared == [u.get("dependencies") is not None
                                for group in ("Outputs", "InitialUnknowns")
                                for u in root2.findall(f"ModelStructure/{group}/Unknown")]
            fmi3_binaries = {n.split("/")[1] for n in fmi3_zip.namelist() if n.startswith("binaries/")}
            fmi2_binaries = {n.split("/")[1] for n in fmi2_zip.namelist() if n.startswith("binaries/")}
        assert "x86_64-linux" in fmi3_binaries
        assert ("x86_64-windows" in fmi3_binaries) == ("win64" in fmi2_binaries)
        capabilities = root3.find("CoSimulation").attrib
        assert capabilities["canGetAndSetFMUState"] == capabilities["canSerializeFMUState"] == "true"
        # Only the bogie's run can end within a step (a wheel off the table).
        assert capabilities["mightReturnEarlyFromDoStep"] == str(name == "CooperriderBogie").lower()


def test_simulate_fmu_gives_the_fmi2_numbers_bit_for_bit(fmi3_paths, fmu_path):
    import fmpy
    # 5 s at 135 m/s: the project table's flange hunting, every output at every 10 ms.
    fmi2 = fmpy.simulate_fmu(str(fmu_path), stop_time=5.0, output_interval=0.01)
    fmi3 = fmpy.simulate_fmu(str(fmi3_paths["CooperriderBogie"]), stop_time=5.0, output_interval=0.01)
    assert fmi3.dtype.names == fmi2.dtype.names and len(fmi3) == len(fmi2) == 501
    assert max(abs(fmi2["front.y"])) > 5e-3  # it hunts, so the comparison means something
    for name in fmi2.dtype.names:
        assert np.array_equal(fmi2[name], fmi3[name]), name
    # The car body under changing bogie loads (inputs held over each step in both).
    times = np.linspace(0.0, 2.0, 201)
    signals = np.zeros(len(times), dtype=[("time", np.float64), ("leading.F_y", np.float64),
                                          ("trailing.M_z", np.float64)])
    signals["time"] = times
    signals["leading.F_y"] = 2e3 * np.sin(7.0 * times)
    signals["trailing.M_z"] = 5e3 * np.cos(3.0 * times)
    car_body_2 = fmpy.simulate_fmu(str(fmu_path.parent / "CarBody.fmu"), stop_time=2.0,
                                   output_interval=0.01, input=signals)
    car_body_3 = fmpy.simulate_fmu(str(fmi3_paths["CarBody"]), stop_time=2.0,
                                   output_interval=0.01, input=signals)
    assert max(abs(car_body_2["leading.y"])) > 1e-5
    for name in car_body_2.dtype.names:
        assert np.array_equal(car_body_2[name], car_body_3[name]), name


def test_fmu_states_replay_bit_for_bit_through_their_bytes(fmi3_model):
    s = Slave3(fmi3_model).start()
    t, h = 0.0, 0.01
    for _ in range(50):
        assert s.step(t, h)[0] == OK
        t += h
    state, at = s.fmu.getFMUState(), t
    data = s.fmu.serializeFMUState(state)

    def run(steps):
        nonlocal t
        out = []
        for _ in range(steps):
            assert s.step(t, h)[0] == OK
            t += h
            out.append(s.real("front.y", "rear.psi", "frame.y"))
        return out

    first = run(40)
    restored = s.fmu.deserializeFMUState(data)
    s.fmu.setFMUState(restored)
    t = at
    assert s.real("time") == [at]
    assert run(40) == first
    damaged = bytearray(data)
    damaged[len(damaged) // 2] ^= 0x40
    with pytest.raises(Exception):
        s.fmu.deserializeFMUState(bytes(damaged))
    assert any("fmi3DeserializeFMUState" in m for m in s.errors())
    s.fmu.freeFMUState(state)
    s.fmu.freeFMUState(restored)
    s.fmu.reset()
    s.start()
    t = 0.0
    fresh = Slave3(fmi3_model, name="fresh").start()
    for _ in range(20):
        assert s.step(t, h)[0] == fresh.step(t, h)[0] == OK
        t += h
        assert s.real("front.y") == fresh.real("front.y")
    s.close()
    fresh.close()


def narrowed(tmp_path):
    from test_fmu import narrow_table
    table = tmp_path / "narrow.dat"
    narrow_table(PROJECT_TABLE, table, 0.002)  # flange hunting at 135 m/s reaches 6.5 mm
    return table


def test_derailment_returns_early_where_the_master_allows_it(fmi3_model, model, tmp_path):
    table = str(narrowed(tmp_path))
    fmi2 = Slave(model).start(string={"contact_table": table})
    t, h = 0.0, 0.01
    raw_step = ctypes.CDLL(fmi2.fmu.dll._name).fmi2DoStep
    raw_step.restype = ctypes.c_int
    component = ctypes.c_void_p(fmi2.fmu.component)
    while raw_step(component, ctypes.c_double(t), ctypes.c_double(h), ctypes.c_int(1)) == OK:
        t += h
    fmi2_last = fmi2.fmu.getRealStatus(2)
    fmi2_y = fmi2.real("front.y", "rear.y")
    fmi2.close()
    derailed_step = t

    for early in (True, False):
        s = Slave3(fmi3_model, early_return=early).start(string={"contact_table": table})
        t = 0.0
        while True:
            status, event, terminate, returned_early, last = s.step(t, h)
            if status != OK or terminate:
                break
            assert last == t + h and not returned_early
            t += h
        assert t == derailed_step and terminate and not event
        assert last == fmi2_last and derailed_step <= last < derailed_step + h
        assert s.real("front.y", "rear.y") == fmi2_y
        assert s.real("time") == [last]
        if early:
            assert (status, returned_early) == (OK, True)
        else:
            assert (status, returned_early) == (DISCARD, False)
        assert any("left the contact table" in m for st, c, m in s.messages if st == DISCARD)
        assert s.step(last, h)[0] == ERROR  # the run has ended
        s.fmu.terminate()
        s.close()


def call(s, name, *args, restype=ctypes.c_int):
    f = getattr(s.raw, name)
    f.restype = restype
    return f(ctypes.c_void_p(s.fmu.component), *args)


def refs(*vrs):
    return (ctypes.c_uint32 * len(vrs))(*vrs)


def test_bad_calls_are_errors_that_name_the_function_and_the_value(fmi3_model):
    s = Slave3(fmi3_model).start()
    V = s.vr["V"]
    values = (ctypes.c_double * 2)()
    assert call(s, "fmi3GetFloat64", refs(V), ctypes.c_size_t(1), values, ctypes.c_size_t(2)) == ERROR
    assert "fmi3GetFloat64: nValues = 2 for 1 value references" in s.errors()[-1]
    assert call(s, "fmi3GetFloat64", refs(987654), ctypes.c_size_t(1), values, ctypes.c_size_t(1)) == ERROR
    assert "fmi3GetFloat64: there is no Real variable with value reference 987654" in s.errors()[-1]
    assert call(s, "fmi3GetInt8", refs(V), ctypes.c_size_t(1), (ctypes.c_int8 * 1)(),
                ctypes.c_size_t(1)) == ERROR
    assert "no Int8 variable with value reference" in s.errors()[-1]
    assert call(s, "fmi3GetInt8", refs(), ctypes.c_size_t(0), None, ctypes.c_size_t(0)) == OK
    assert call(s, "fmi3SetFloat64", refs(s.vr["time"]), ctypes.c_size_t(1),
                (ctypes.c_double * 1)(3.0), ctypes.c_size_t(1)) == ERROR
    assert "independent variable 'time'" in s.errors()[-1]
    assert call(s, "fmi3SetFloat64", refs(V), ctypes.c_size_t(1),
                (ctypes.c_double * 1)(float("nan")), ctypes.c_size_t(1)) == ERROR
    assert "fmi3SetFloat64: V = NaN is not finite" in s.errors()[-1] \
        or "fmi3SetFloat64: V = nan" in s.errors()[-1].lower()
    assert call(s, "fmi3EnterEventMode") == ERROR and "hasEventMode" in s.errors()[-1]
    null = ctypes.POINTER(ctypes.c_bool)()
    assert call(s, "fmi3DoStep", ctypes.c_double(0.0), ctypes.c_double(0.01), ctypes.c_bool(True),
                null, null, null, ctypes.POINTER(ctypes.c_double)()) == ERROR
    assert "fmi3DoStep: argument" in s.errors()[-1] and "is NULL" in s.errors()[-1]
    # An FMI 2.0 function on an FMI 3.0 instance is refused, not run.
    assert call(s, "fmi2DoStep", ctypes.c_double(0.0), ctypes.c_double(0.01), ctypes.c_int(1)) == ERROR
    assert "fmi2DoStep: the instance was made by fmi3InstantiateCoSimulation" in s.errors()[-1]
    # A Boolean byte other than 0 or 1 is true, not undefined behaviour.
    fix = s.vr["fix_frame"]
    s.fmu.reset()
    assert call(s, "fmi3SetBoolean", refs(fix), ctypes.c_size_t(1), (ctypes.c_uint8 * 1)(2),
                ctypes.c_size_t(1)) == OK
    got = (ctypes.c_uint8 * 1)(7)
    assert call(s, "fmi3GetBoolean", refs(fix), ctypes.c_size_t(1), got, ctypes.c_size_t(1)) == ERROR
    s.fmu.enterInitializationMode()
    assert call(s, "fmi3GetBoolean", refs(fix), ctypes.c_size_t(1), got, ctypes.c_size_t(1)) == OK
    assert got[0] == 1
    s.close()


def test_instantiation_refuses_a_wrong_token_and_the_other_interfaces(fmi3_model):
    from fmpy.fmi3 import fmi3LogMessageCallback
    md, unzipdir = fmi3_model
    lib = ctypes.CDLL(f"{unzipdir}/binaries/x86_64-linux/CooperriderBogie.so")
    messages = []
    logger = fmi3LogMessageCallback(lambda env, status, category, message: messages.append(message.decode()))
    co_simulation = lib.fmi3InstantiateCoSimulation
    co_simulation.restype = ctypes.c_void_p
    resources = f"{unzipdir}/resources/".encode()
    got = co_simulation(b"x", b"{00000000-0000-0000-0000-000000000000}", resources, False, False,
                        False, False, None, ctypes.c_size_t(0), None, logger, None)
    assert got is None
    assert "fmi3InstantiateCoSimulation: instantiationToken {00000000" in messages[-1]
    model_exchange = lib.fmi3InstantiateModelExchange
    model_exchange.restype = ctypes.c_void_p
    assert model_exchange(b"x", md.guid.encode(), resources, False, False, None, logger) is None
    assert "Model Exchange is not provided" in messages[-1]
    assert co_simulation(None, md.guid.encode(), resources, False, False, False, False, None,
                         ctypes.c_size_t(0), None, logger, None) is None
    assert "instanceName is NULL" in messages[-1]
    lib.fmi3GetVersion.restype = ctypes.c_char_p
    assert lib.fmi3GetVersion() == b"3.0"


def test_the_independent_variable_time_is_read_in_both_standards(fmi3_model, model):
    s3 = Slave3(fmi3_model).start()
    s2 = Slave(model).start()
    for k in range(3):
        assert s3.step(k * 0.25, 0.25)[0] == OK
        s2.fmu.doStep(k * 0.25, 0.25)
    assert s3.real("time") == [0.75]
    assert s2.fmu.getReal([s2.vr["time"]]) == [0.75]
    s3.close()
    s2.close()


def test_the_wagon_as_an_ssp_of_fmi3_fmus_runs_the_fmi2_ssp_bit_for_bit(fmu_path):
    """dist/fmi3/vehicle.ssp (the same SystemStructure.ssd over the FMI 3.0 FMUs) under
    the project's FMPy master, inputs held over each 1 ms step: every sampled output of
    1 s at 135 m/s with the trailing bogie disturbed equals the FMI 2.0 SSP's."""
    from cooperrider_bogie import cosimulation as cosim
    from cooperrider_bogie.cosimulation import fmpy_master
    outputs = [f"{b}.{n}" for b in ("leading", "trailing")
               for n in ("front.y", "rear.y", "frame.y", "frame.psi")] + ["car_body.centre_of_mass.y"]
    runs = []
    for ssp in (fmu_path.parent / "vehicle.ssp", fmu_path.parent / "fmi3" / "vehicle.ssp"):
        system = cosim.read_system(ssp)
        master = fmpy_master.FmpyMaster(system, start_values={"trailing": {"front.y_start": 0.003}})
        try:
            runs.append(master.run(1.0, 1e-3, outputs, 0.01))
        finally:
            master.close()
    fmi2, fmi3 = runs
    assert fmi2.shape == fmi3.shape == (101, len(outputs) + 1)
    assert np.max(np.abs(fmi2[:, 5])) > 1e-4  # the trailing bogie moves
    assert np.array_equal(fmi2, fmi3)
    system = cosim.read_system(fmu_path.parent / "fmi3" / "vehicle.ssp")
    with pytest.raises(cosim.WiringError, match="FMI 3.0 FMU, which takes no input derivatives"):
        fmpy_master.FmpyMaster(system, extrapolate=True)


def test_the_conversion_refuses_what_fmi3_cannot_say():
    """The FMI 3.0 description is generated: a text naming an FMI 2.0 function without
    an FMI 3.0 counterpart, or a type it does not convert, stops the build by name."""
    from cooperrider_bogie.fmi3_description import ConversionError, convert
    from conftest import ROOT
    original = (ROOT / "fmus" / "CarBody" / "modelDescription.xml").read_text()
    named = original.replace('description="initialization and other events"',
                             'description="see fmi2SetRealInputDerivatives"')
    with pytest.raises(ConversionError, match="log category logEvents: names "
                                              "fmi2SetRealInputDerivatives"):
        convert(named.encode(), False)
    with pytest.raises(ConversionError, match="fmiVersion '1.0'"):
        convert(original.replace('fmiVersion="2.0"', 'fmiVersion="1.0"').encode(), False)
    # What it writes for a String's start, and the dependencies by value reference.
    root = ET.fromstring(convert(original.encode(), False))
    track = root.find("ModelVariables/String[@name='track']")
    assert track.find("Start").get("value") == "" and "start" not in track.attrib
    references = {v.get("name"): v.get("valueReference") for v in root.find("ModelVariables")}
    first = root.find("ModelStructure/InitialUnknown")
    old = ET.fromstring(original.encode())
    old_first = old.find("ModelStructure/InitialUnknowns/Unknown")
    assert len(old_first.get("dependencies").split()) == 12
    names = [v.get("name") for v in old.find("ModelVariables")]
    assert first.get("valueReference") == references[names[int(old_first.get("index")) - 1]]
    assert first.get("dependencies").split() == [
        references[names[int(i) - 1]] for i in old_first.get("dependencies").split()]
