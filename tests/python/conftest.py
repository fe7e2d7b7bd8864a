"""Fixtures of the FMU tests: the FMU built once per session from the current sources,
the engine's command line for comparisons, and FMPy helpers."""

import ctypes
import functools
import itertools
import pathlib
import subprocess
import weakref

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFERENCE_TABLE = ROOT.parent / "shared" / "data" / "reference" / "RSGEO_DTU_S1002_UIC60_1in40.dat"
PROJECT_TABLE = ROOT / "resources" / "rsgeo.dat"


def build_fmu(out, table=None):
    """Builds the FMU from the current sources (release library), optionally with a
    contact table other than the project's own."""
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    command = [str(ROOT / "scripts" / "build-fmu"), "--out", str(out)]
    if table is not None:
        command += ["--table", str(table)]
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True)
    return out


# Two runs of the FMU with different internal step sequences at the default tolerance
# (different communication points, another master) part along the project table's flange
# cycle, which crosses the table's contact jumps: the engine's tolerance test
# (tests/behaviour.rs) holds the integrator error within 0.5 % of the cycle's amplitude,
# which exceeds 5 mm. On the reference table's smooth cycle they agree to atol.
STEP_SEQUENCE_BAR = 5e-3 * 5e-3  # m

REFERENCE_ABSENT = (f"the reference table {REFERENCE_TABLE} is absent (third-party data, read from "
                    "../shared/); this test checks figures the spec states for it")


@pytest.fixture(scope="session")
def reference_table():
    if not REFERENCE_TABLE.is_file():
        pytest.skip(REFERENCE_ABSENT)
    return REFERENCE_TABLE


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory):
    """The FMU as shipped: built without --table, carrying resources/rsgeo.dat, the
    project's own table. Every test that does not check the reference table's particular
    figures uses it, so that a fresh clone tests itself."""
    return build_fmu(tmp_path_factory.mktemp("fmu") / "CooperriderBogie.fmu")


@pytest.fixture(scope="session")
def reference_fmu_path(tmp_path_factory, reference_table):
    """The FMU built with the third-party reference table, on which the spec states its
    expected figures (decay at 40 m/s, asymmetric hunting at 135 m/s)."""
    return build_fmu(tmp_path_factory.mktemp("reference") / "CooperriderBogie.fmu", reference_table)


@pytest.fixture(scope="session")
def car_body_path(fmu_path):
    """The car-body FMU, packaged by the same scripts/build-fmu run beside the bogie's."""
    path = fmu_path.parent / "CarBody.fmu"
    assert path.is_file(), "scripts/build-fmu did not write CarBody.fmu beside the bogie's FMU"
    return path


@pytest.fixture(scope="session")
def car_body_model(car_body_path):
    return extracted(car_body_path)


@pytest.fixture(scope="session")
def fmi3_paths(fmu_path):
    """The FMI 3.0 FMUs, which the same scripts/build-fmu run writes in fmi3/."""
    folder = fmu_path.parent / "fmi3"
    paths = {name: folder / f"{name}.fmu" for name in ("CooperriderBogie", "CarBody")}
    for path in paths.values():
        assert path.is_file(), f"scripts/build-fmu did not write {path}"
    return paths


@pytest.fixture(scope="session")
def fmi3_model(fmi3_paths):
    return extracted(fmi3_paths["CooperriderBogie"])


@pytest.fixture(scope="session")
def fmi3_car_body_model(fmi3_paths):
    return extracted(fmi3_paths["CarBody"])


@pytest.fixture(scope="session")
def bogie_cli(fmu_path):
    # fmu_path has run `cargo build --release`, which builds the command line too.
    path = ROOT / "target" / "release" / "bogie"
    assert path.is_file()
    return path


def extracted(path):
    from fmpy import extract, read_model_description
    return read_model_description(str(path)), extract(str(path))


@pytest.fixture(scope="session")
def model(fmu_path):
    return extracted(fmu_path)


@pytest.fixture(scope="session")
def reference_model(reference_fmu_path):
    return extracted(reference_fmu_path)


# FMPy's logger proxy, which formats the FMU's printf-like messages, forwards them to one
# logger for the whole process: the one registered last. So every Slave registers the
# same logger, made once and never freed, and it hands each message to the Slave that
# the FMU's componentEnvironment names. (With a logger per Slave, the messages of every
# instance went to the Slave made last, and would have reached a freed callback once
# that Slave was collected.)
SLAVES = weakref.WeakValueDictionary()
ENVIRONMENTS = itertools.count(1)


@functools.cache
def shared_logger():
    from fmpy.fmi2 import fmi2CallbackLoggerTYPE

    def log(environment, instance, status, category, message):
        slave = SLAVES.get(environment)
        if slave is not None:
            slave.messages.append((status, category.decode(), message.decode(errors="replace")))

    return fmi2CallbackLoggerTYPE(log)


class Slave:
    """An FMU2Slave with a logger that records every message of its instance."""

    def __init__(self, model, name="bogie", logging=False):
        import fmpy
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions)
        from fmpy.logging import addLoggerProxy
        md, unzipdir = model
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages = []
        environment = next(ENVIRONMENTS)
        SLAVES[environment] = self

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = shared_logger()
        self.callbacks.componentEnvironment = environment
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        addLoggerProxy(ctypes.byref(self.callbacks))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging)
        self.closed = False

    def start(self, start_time=0.0, stop_time=None, real=None, boolean=None, string=None):
        f = self.fmu
        f.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.set(real, boolean, string)
        f.enterInitializationMode()
        f.exitInitializationMode()
        return self

    def set(self, real=None, boolean=None, string=None):
        f = self.fmu
        if real:
            f.setReal([self.vr[n] for n in real], list(real.values()))
        if boolean:
            f.setBoolean([self.vr[n] for n in boolean], list(boolean.values()))
        if string:
            f.setString([self.vr[n] for n in string], list(string.values()))

    def real(self, *names):
        values = self.fmu.getReal([self.vr[n] for n in names])
        return values if len(names) > 1 else values[0]

    def errors(self):
        return [m for s, c, m in self.messages if s >= 2]

    def close(self):
        if self.closed:
            return
        self.closed = True
        self.fmu.freeInstance()


@pytest.fixture
def slave(model):
    made = []

    def make(**kwargs):
        s = Slave(model, **kwargs)
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()
