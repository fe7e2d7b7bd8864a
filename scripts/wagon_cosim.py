"""The wagon as a co-simulation (issue 9 part 4, docs/vehicle.md): `vehicle.ssp` (SSP 1.0:
two CooperriderBogie FMUs and the CarBody FMU wired at their car-body ports) read,
checked and run by libcosim or by a plain FMPy master loop.

`read_system` reads the SSP and checks its wiring against the FMUs' own model
descriptions: every connection joins an output to an input of the same type and unit,
every connector and parameter exists. A fault is a `WiringError` naming the
connection, the variable and the mismatch, before any FMU is instantiated.

`FmpyMaster` steps the three FMUs with a fixed communication step, Jacobi style: at each
communication point every output is read, every input set, then every FMU steps. With
`extrapolate=True` it also gives each input the derivative of its source's last two
values (fmi2SetRealInputDerivatives), so that the inputs are linear, not held, over the
step; both FMUs apply input derivatives within the step.

`run_libcosim` runs the same SSP with libcosim's fixed-step algorithm (inputs held), at
the communication step asked for and with the SSP's number of worker threads
(`numWorkerThreads` of its `osp:FixedStepAlgorithm`; `vehicle.ssp` has 0, the FMUs'
steps on the master's own thread, see `run_libcosim`).

Both masters take every start value and sampled output by the type its FMU declares.
FMI numbers value references per type (the bogie's Integer max_internal_steps and its
Real r0 are both 3), so a value of another type is refused by name, never converted.
"""

import contextlib
import functools
import math
import numbers
import os
import pathlib
import re
import shutil
import tempfile
import weakref
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from xml.sax.saxutils import quoteattr

import numpy as np

import fmu_file

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
# libcosim's annotations (its algorithm, in the DefaultExperiment).
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"


class WiringError(Exception):
    """The SSP cannot be run as written: what, where, which value."""


class StepError(Exception):
    """An FMU refused a step (e.g. a wheel left the contact table): which FMU, when and
    what it logged."""


@dataclass
class Component:
    name: str
    source: str
    path: pathlib.Path
    model_description: object
    variables: dict
    parameters: dict = field(default_factory=dict)


@dataclass
class Connection:
    start: tuple
    end: tuple

    def __str__(self):
        return f"{self.start[0]}.{self.start[1]} -> {self.end[0]}.{self.end[1]}"


@dataclass
class System:
    ssp: pathlib.Path
    directory: pathlib.Path
    components: dict
    connections: list
    default_step: float | None
    stop_time: float | None
    # libcosim's worker threads (the algorithm's numWorkerThreads), None where unnamed.
    workers: int | None = None
    # Whether the SSP names an osp:FixedStepAlgorithm, where libcosim reads both.
    has_algorithm: bool = False


def unpack(ssp, directory=None):
    """The SSP's folder: `ssp` itself when it is one, else its archive extracted into
    `directory` (by default a temporary folder, removed with the `System` read from it)."""
    ssp = pathlib.Path(ssp)
    if ssp.is_dir():
        return ssp
    if not ssp.is_file():
        raise WiringError(f"{ssp}: no such SSP file")
    directory = pathlib.Path(directory or tempfile.mkdtemp(prefix="wagon-ssp-"))
    try:
        with zipfile.ZipFile(ssp) as z:
            z.extractall(directory)
    except zipfile.BadZipFile as e:
        raise WiringError(f"{ssp}: not an SSP archive ({e})") from None
    return directory


def _unit(variable):
    return getattr(variable, "unit", None) or (variable.declaredType.unit if variable.declaredType else None)


def read_system(ssp, directory=None):
    """Reads and checks the SSP (an archive or its folder)."""
    folder = unpack(ssp, directory)
    temporary = directory is None and folder != pathlib.Path(ssp)
    try:
        system = _read(ssp, folder)
    except Exception:
        if temporary:
            shutil.rmtree(folder, ignore_errors=True)
        raise
    if temporary:
        weakref.finalize(system, shutil.rmtree, folder, True)
    return system


def _read(ssp, folder):
    ssd_path = folder / "SystemStructure.ssd"
    if not ssd_path.is_file():
        raise WiringError(f"{ssp}: no SystemStructure.ssd")
    # Messages name the SSD as the user knows it: in the archive they gave, not in the
    # temporary folder it was extracted to.
    if folder != pathlib.Path(ssp):
        ssd_path = f"{ssp}: SystemStructure.ssd"
    try:
        root = ET.parse(folder / "SystemStructure.ssd").getroot()
    except ET.ParseError as e:
        raise WiringError(f"{ssd_path}: not XML ({e})") from None
    system = root.find("ssd:System", NS)
    if system is None:
        raise WiringError(f"{ssd_path}: no <ssd:System>")
    components = {}
    for element in system.findall("ssd:Elements/ssd:Component", NS):
        name, source = element.get("name"), element.get("source")
        if not name or not source:
            raise WiringError(f"{ssd_path}: a component lacks its name or source ({dict(element.attrib)})")
        if name in components:
            raise WiringError(f"component '{name}' is declared twice")
        path = folder / source
        if not path.is_file():
            raise WiringError(f"component '{name}': its FMU {source} is not in the SSP")
        md = model_description_of(name, source, path)
        variables = {v.name: v for v in md.modelVariables}
        component = Component(name, source, path, md, variables)
        for connector in element.findall("ssd:Connectors/ssd:Connector", NS):
            cname, kind = connector.get("name"), connector.get("kind")
            variable = variables.get(cname)
            if variable is None:
                raise WiringError(f"component '{name}': connector '{cname}' is no variable of {source}")
            if kind in ("input", "output") and variable.causality != kind:
                raise WiringError(f"component '{name}': connector '{cname}' is declared {kind}; "
                                  f"{source} has it as {variable.causality}")
            real = connector.find("ssc:Real", NS)
            if real is not None and real.get("unit") not in (None, _unit(variable)):
                raise WiringError(f"component '{name}': connector '{cname}' has unit {real.get('unit')}; "
                                  f"{source} has {_unit(variable)}")
        for binding in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            if binding.get("source"):
                raise WiringError(f"component '{name}': parameter values from a file "
                                  f"(source=\"{binding.get('source')}\") are not read; give them inline")
        for parameter in element.findall(".//ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
            pname = parameter.get("name")
            variable = variables.get(pname)
            if variable is None or variable.causality not in ("parameter", "input"):
                what = "no variable" if variable is None else f"an {variable.causality}"
                raise WiringError(f"component '{name}': parameter '{pname}' is {what} of {source}")
            real = parameter.find("ssv:Real", NS)
            if real is None or variable.type != "Real":
                raise WiringError(f"component '{name}': parameter '{pname}' needs an ssv:{variable.type} value")
            try:
                value = float(real.get("value"))
            except (TypeError, ValueError):
                raise WiringError(f"component '{name}': parameter '{pname}' has the value "
                                  f"{real.get('value')!r}, not a number") from None
            if not math.isfinite(value):
                raise WiringError(f"component '{name}': parameter '{pname}' = {value} is not finite")
            component.parameters[pname] = value
        components[name] = component
    connections = []
    fed = {}
    for k, c in enumerate(system.findall("ssd:Connections/ssd:Connection", NS), start=1):
        connection = Connection((c.get("startElement"), c.get("startConnector")),
                                (c.get("endElement"), c.get("endConnector")))
        where = f"connection {k} ({connection})"
        if any(child.tag.endswith("Transformation") for child in c):
            raise WiringError(f"{where}: transformations of connections are not supported; "
                              "the ports are wired one to one")
        ends = []
        for (element, connector), role in [(connection.start, "output"), (connection.end, "input")]:
            component = components.get(element)
            if component is None:
                raise WiringError(f"{where}: no component '{element}' (components: {', '.join(components)})")
            variable = component.variables.get(connector)
            if variable is None:
                raise WiringError(f"{where}: {component.source} ('{element}') has no variable '{connector}'")
            if variable.causality != role:
                raise WiringError(f"{where}: '{element}.{connector}' is an {variable.causality}, "
                                  f"the connection needs an {role} there")
            ends.append(variable)
        source, sink = ends
        if source.type != sink.type:
            raise WiringError(f"{where}: type {source.type} into {sink.type}")
        if _unit(source) != _unit(sink):
            raise WiringError(f"{where}: unit {_unit(source)} into {_unit(sink)}")
        if connection.end in fed:
            raise WiringError(f"{where}: input '{connection.end[0]}.{connection.end[1]}' is already "
                              f"fed by {fed[connection.end]}")
        fed[connection.end] = connection
        connections.append(connection)
    step, stop, workers = None, None, None
    algorithms = fixed_step_algorithms(root)
    experiment = root.find("ssd:DefaultExperiment", NS)
    if experiment is not None:
        stop = experiment_times(ssd_path, experiment)
    if len(algorithms) > 1:
        raise WiringError(f"{ssd_path}: {len(algorithms)} osp:FixedStepAlgorithm elements; "
                          "libcosim takes one")
    if algorithms:
        algorithm = algorithms[0]
        text = algorithm.get("baseStepSize")
        step = number_or_nan(text)
        if not (step > 0 and math.isfinite(step)):
            raise WiringError(f"{ssd_path}: osp:FixedStepAlgorithm has baseStepSize={text!r}, "
                              "not a finite step > 0 s")
        text = algorithm.get("numWorkerThreads")
        if text is not None:
            # libcosim reads an unsigned int.
            if re.fullmatch("[0-9]+", text) is None or int(text) > 2**32 - 1:
                raise WiringError(f"{ssd_path}: osp:FixedStepAlgorithm has numWorkerThreads="
                                  f"{text!r}, not a whole number from 0 to 4294967295")
            workers = int(text)
    return System(pathlib.Path(ssp), folder, components, connections, step, stop, workers,
                  bool(algorithms))


def model_description_of(name, source, path):
    """The model description of the FMU `path` (component `name`, `source` in the SSD),
    checked to be a co-simulation FMU with a binary for this platform: a damaged or
    foreign FMU is a WiringError naming it, in both masters, before either loads it."""
    try:
        return fmu_file.checked_model_description(path)
    except fmu_file.FmuFault as fault:
        raise WiringError(f"component '{name}': its FMU {source} {fault}") from None


def number_or_nan(text):
    """The number an SSD attribute's `text` spells, NaN where it is absent (None) or
    spells none, so that one finiteness check refuses all three."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def experiment_times(ssd_path, experiment):
    """The DefaultExperiment's stopTime in seconds (None when it names none), checked.
    libcosim would start at the SSP's startTime, while the FMPy master and the sample
    times of both start at 0 s; so a startTime other than 0 is refused, and the two
    masters cannot part."""
    times = {}
    for attribute in ("startTime", "stopTime"):
        text = experiment.get(attribute)
        if text is None:
            continue
        times[attribute] = number_or_nan(text)
        if not math.isfinite(times[attribute]):
            raise WiringError(f"{ssd_path}: ssd:DefaultExperiment has {attribute}={text!r}, "
                              "not a finite number of seconds")
    if times.get("startTime", 0.0) != 0.0:
        raise WiringError(f"{ssd_path}: ssd:DefaultExperiment has startTime="
                          f"{experiment.get('startTime')!r}; the masters start at 0 s")
    stop = times.get("stopTime")
    if stop is not None and not stop > 0.0:
        raise WiringError(f"{ssd_path}: ssd:DefaultExperiment has stopTime="
                          f"{experiment.get('stopTime')!r}, not after its start at 0 s")
    return stop


def fixed_step_algorithms(root):
    """The SSD's osp:FixedStepAlgorithm elements (libcosim's annotation of its
    DefaultExperiment, whatever the prefix)."""
    return [e for e in root.iter() if e.tag == f"{{{OSP}}}FixedStepAlgorithm"]


@dataclass
class Buffer:
    """One FMU's side of the exchange: its value references, and the values (and for
    inputs the derivatives and their orders) as FMI arrays, made once."""
    slave: object
    n: int
    vrs: object
    values: object
    rates: object
    orders: object
    # The connections of each slot, in the system's order.
    connections: list

    @classmethod
    def of(cls, slave, vrs, connections):
        from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

        n = len(vrs)
        return cls(slave, n, (fmi2ValueReference * n)(*vrs), (fmi2Real * n)(), (fmi2Real * n)(),
                   (fmi2Integer * n)(*[1] * n), list(connections))


class FmpyMaster:
    """A plain FMPy master loop over the system's FMUs (see the module's text)."""

    def __init__(self, system, start_values=None, extrapolate=False):
        import ctypes

        import fmpy
        from fmpy.fmi1 import FMICallException
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)
        from fmpy.logging import addLoggerProxy

        self.system = system
        self.extrapolate = extrapolate
        self.slaves = {}
        self.messages = []
        self.unzipped = []

        def log(env, instance, status, category, message):
            self.messages.append((instance.decode(), status, message.decode(errors="replace")))

        # The FMUs' messages (warnings, errors, why a step was discarded) are kept for the
        # error a failed step raises.
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        addLoggerProxy(ctypes.byref(self.callbacks))
        starts = start_values_of(system, start_values)
        for name, component in system.components.items():
            try:
                self.slaves[name] = self.start(name, component, starts.get(name, []))
            except (FMICallException, WiringError) as e:
                if isinstance(e, WiringError):
                    self.close()
                    raise
                # The message first: closing makes the FMUs log their own.
                error = self.refused(name, "initialization", e)
                self.close()
                raise error from None
        # The connections grouped by source and by sink, so that an exchange is one
        # fmi2GetReal per source FMU and one fmi2SetReal (and
        # fmi2SetRealInputDerivatives) per sink, each into arrays made once: FMPy's
        # getReal and setReal make theirs at every call, and with numpy's indexing that
        # was most of the master's time.
        self.sources = [Buffer.of(self.slaves[element], vrs, ks)
                        for element, (vrs, ks) in self.grouped([c.start for c in system.connections]).items()]
        self.sinks = [Buffer.of(self.slaves[element], vrs, ks)
                      for element, (vrs, ks) in self.grouped([c.end for c in system.connections]).items()]

        def slots(buffers):
            """{connection: (its buffer, its slot there)}."""
            return {k: (b, at) for b in buffers for at, k in enumerate(b.connections)}

        # Each connection, from its slot in its source's buffer to its slot in its sink's.
        source_slots, sink_slots = slots(self.sources), slots(self.sinks)
        self.routes = [(*source_slots[k], *sink_slots[k]) for k in range(len(system.connections))]
        self.previous = None

    def start(self, name, component, start_values):
        """Instantiates and initializes one FMU with the SSP's parameters and
        `start_values` ([(type, value reference, value)], `start_values_of`) over them."""
        from fmpy import extract
        from fmpy.fmi2 import FMU2Slave

        md = component.model_description
        unzipped = extract(str(component.path))
        self.unzipped.append(unzipped)
        try:
            slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                              modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        except Exception as e:  # FMPy's, for a library the system cannot load
            raise WiringError(f"component '{name}': {component.source} cannot be loaded ({e})") from None
        try:
            slave.instantiate(callbacks=self.callbacks)
        except Exception:  # FMPy's, for fmi2Instantiate returning NULL
            slave.freeLibrary()
            said = [m for instance, _, m in self.messages if instance == name]
            raise WiringError(f"component '{name}': fmi2Instantiate of {component.source} failed: "
                              f"{said[-1] if said else 'the FMU logged nothing'}") from None
        self.slaves[name] = slave
        slave.setupExperiment(startTime=0.0)
        parameters = [start_value(name, component, vname, value)
                      for vname, value in component.parameters.items()]
        setters = {"Real": slave.setReal, "Integer": slave.setInteger,
                   "Boolean": slave.setBoolean, "String": slave.setString}
        # The start values after the SSP's parameters: the later value is the one kept.
        for kind, vr, value in parameters + start_values:
            setters[kind]([vr], [value])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        return slave

    def grouped(self, variables):
        """{element: (value references, positions in `variables`)} of the
        (element, variable name) pairs `variables`, so that each FMU is called once."""
        groups = {}
        for k, (element, name) in enumerate(variables):
            vrs, positions = groups.setdefault(element, ([], []))
            vrs.append(self.vr(element, name))
            positions.append(k)
        return groups

    def vr(self, element, name):
        return self.system.components[element].variables[name].valueReference

    def get(self, element, names):
        return self.slaves[element].getReal([real_output(self.system, f"{element}.{n}")[1]
                                             for n in names])

    def exchange(self, t, h):
        """Every connection's value from its source's output to its sink's input; with
        extrapolation also the derivative of the last two values. `t` is the
        communication point, for the error of a call an FMU refuses."""
        from fmpy.fmi1 import FMICallException

        function, buffer = "fmi2GetReal", None
        try:
            for buffer in self.sources:
                buffer.slave.fmi2GetReal(buffer.slave.component, buffer.vrs, buffer.n, buffer.values)
            values = [source.values[at] for source, at, _, _ in self.routes]
            for (_, _, sink, at), value in zip(self.routes, values):
                sink.values[at] = value
            function = "fmi2SetReal"
            for buffer in self.sinks:
                buffer.slave.fmi2SetReal(buffer.slave.component, buffer.vrs, buffer.n, buffer.values)
            if self.extrapolate and self.previous is not None:
                for (_, _, sink, at), value, previous in zip(self.routes, values, self.previous):
                    sink.rates[at] = (value - previous) / h
                function = "fmi2SetRealInputDerivatives"
                for buffer in self.sinks:
                    buffer.slave.fmi2SetRealInputDerivatives(buffer.slave.component, buffer.vrs, buffer.n,
                                                             buffer.orders, buffer.rates)
        except FMICallException as e:
            raise self.refused(buffer.slave.instanceName, f"{function} at t = {t:.6g} s", e) from None
        self.previous = values

    def refused(self, name, what, error):
        """The StepError of a call the FMU `name` refused, with its last message."""
        said = [m for instance, status, m in self.messages if instance == name and status >= 2]
        return StepError(f"{name}: {what} failed ({error}): {said[-1] if said else 'the FMU logged nothing'}")

    def run(self, stop_time, step_size, outputs, output_interval=None, progress=False):
        """Steps to `stop_time`; samples `outputs` ("element.variable") every
        `output_interval` (a multiple of `step_size`). Communication points are k·h.
        `progress`: a bar on a terminal (tqdm; none when stderr is not one)."""
        from tqdm import tqdm

        every = steps_per_output(output_interval or step_size, step_size)
        n = whole_multiple(stop_time, step_size, "stop time", "communication step")
        # One getReal per FMU and sample: each bogie evaluates all its outputs per call.
        for name in outputs:
            real_output(self.system, name)
        sampled = self.grouped([o.split(".", 1) for o in outputs])
        rows = []
        bar = tqdm(total=n, unit="step", desc="wagon", disable=None if progress else True)
        for k in range(n + 1):
            # The stop time closes the series where the interval does not land on it.
            if k % every == 0 or k == n:
                row = np.empty(len(outputs) + 1)
                row[0] = k * step_size
                for element, (vrs, columns) in sampled.items():
                    row[1 + np.array(columns)] = self.slaves[element].getReal(vrs)
                rows.append(row)
                bar.update(min(every, n - bar.n))
            if k < n:
                self.exchange(k * step_size, step_size)
                for name, slave in self.slaves.items():
                    self.do_step(name, slave, k * step_size, step_size)
        bar.close()
        return np.array(rows)

    def do_step(self, name, slave, t, h):
        from fmpy.fmi1 import FMICallException
        from fmpy.fmi2 import fmi2True

        try:
            slave.fmi2DoStep(slave.component, t, h, fmi2True)
        except FMICallException as e:
            raise self.refused(name, f"fmi2DoStep from t = {t:.6g} s", e) from None

    def close(self):
        from fmpy.fmi1 import FMICallException

        for slave in self.slaves.values():
            try:
                slave.terminate()
            except FMICallException:
                pass  # an FMU that failed a step may refuse it; it is freed all the same
            slave.freeInstance()
        self.slaves = {}
        for folder in self.unzipped:
            shutil.rmtree(folder, ignore_errors=True)
        self.unzipped = []


# Up to 2^53 every count is exact in a float; beyond, k·h no longer numbers every
# communication point (and the engine's masters refuse such a grid too).
MAX_POINTS = 2 ** 53


def whole_multiple(span, unit, what, unit_name):
    """How many `unit`s (seconds) make `span`: the masters stop and sample at
    communication points only, so a span that is not a whole number of them (which
    would end or sample elsewhere than asked) is refused by name, and so is one of more
    than 2^53 of them."""
    for name, value in ((unit_name, unit), (what, span)):
        if not (value > 0 and math.isfinite(value)):
            raise ValueError(f"{name} {value} s must be finite and > 0")
    ratio = span / unit
    if not ratio <= MAX_POINTS:
        raise ValueError(f"{what} {span} s makes {ratio:.3e} {unit_name}s of {unit} s, more "
                         f"than the 2^53 = {MAX_POINTS:.3e} a run can count exactly")
    n = round(ratio)
    if n < 1 or abs(n * unit - span) > 1e-9 * unit:
        raise ValueError(f"{what} {span} s is not a multiple of the {unit_name} {unit} s")
    return n


def steps_per_output(output_interval, step_size):
    """How many communication steps one output interval spans (`whole_multiple`)."""
    return whole_multiple(output_interval, step_size, "output interval", "communication step")


def nanoseconds(seconds, what):
    """`seconds` in libcosim's unit of time, integer nanoseconds; a time with a part of
    a nanosecond is refused by name rather than rounded."""
    exact = seconds * 1e9
    ns = round(exact)
    if ns < 1 or abs(ns - exact) > max(1e-6, 1e-12 * ns):
        raise ValueError(f"{what} {seconds} s is not a whole number of nanoseconds, the unit "
                         f"libcosim counts time in")
    return ns


def real_output(system, name):
    """The component and value reference of `name` ("element.variable"), checked: the
    masters sample Real variables only, so any other type is refused by name (read as
    a Real, its value reference would be another variable's)."""
    element, _, vname = name.partition(".")
    component = system.components.get(element)
    if component is None:
        raise WiringError(f"output '{name}': no component '{element}' "
                          f"(components: {', '.join(system.components)})")
    variable = component.variables.get(vname)
    if variable is None:
        raise WiringError(f"output '{name}': {component.source} has no variable '{vname}'")
    if variable.type != "Real":
        raise WiringError(f"output '{name}' is {variable.type}; the masters sample Real "
                          "variables only")
    return element, variable.valueReference


def start_value(element, component, vname, value):
    """(type, value reference, value) of a start value for `element.vname`, checked
    against the variable's declared type: a value of another kind is refused by name,
    never converted (bool("false") is True, and a Real written to an Integer's value
    reference lands on another variable)."""
    variable = component.variables.get(vname)
    if variable is None:
        raise WiringError(f"start value for '{element}.{vname}': {component.source} has no "
                          "such variable")
    kind = variable.type
    is_bool = isinstance(value, (bool, np.bool_))
    accepted = {
        "Real": isinstance(value, numbers.Real) and not is_bool,
        "Integer": isinstance(value, numbers.Integral) and not is_bool,
        "Boolean": is_bool,
        "String": isinstance(value, str),
    }.get(kind, False)
    if not accepted:
        raise WiringError(f"start value for '{element}.{vname}': {value!r} is no {kind}")
    converted = {"Real": float, "Integer": int, "Boolean": bool, "String": str}[kind](value)
    return kind, variable.valueReference, converted


def start_values_of(system, start_values):
    """`start_values` ({element: {variable: value}}) as {element: [(type, value
    reference, value)]}, every one checked (`start_value`) and an element the system
    does not have refused by name, before any FMU is instantiated."""
    checked = {}
    for element, values in (start_values or {}).items():
        component = system.components.get(element)
        if component is None:
            raise WiringError(f"start values for '{element}': no such component "
                              f"(components: {', '.join(system.components)})")
        checked[element] = [start_value(element, component, vname, value)
                            for vname, value in values.items()]
    return checked


def current_core():
    """The core this thread is running on now (Linux: field 39 of its /proc stat)."""
    with open("/proc/thread-self/stat") as f:
        stat = f.read()
    # The command name in parentheses may hold spaces; the fields after it start at 3.
    return int(stat.rsplit(")", 1)[1].split()[39 - 3])


@contextlib.contextmanager
def on_one_core(core=None):
    """This thread, and the threads it starts meanwhile, on one of the cores it may use:
    `core`, or by default the one it is running on now. Runs side by side in several
    processes each stay on their own core that way (the lowest core for all of them
    would put every run on one); to be sure, give each run its own `core`.

    With a pool of worker threads (`run_libcosim`'s `workers`, an SSP's numWorkerThreads)
    libcosim hands each FMU's step to a worker; on a virtual machine a hand-off to
    another core and back can cost more than the step, and on one core the threads hand
    over without waking another. `vehicle.ssp` names no workers, which is faster still.
    libcosim creates its threads with the execution, so that must happen inside."""
    if not hasattr(os, "sched_setaffinity"):
        raise OSError("running on one core needs sched_setaffinity (Linux)")
    allowed = os.sched_getaffinity(0)
    if core is None:
        core = current_core()
    elif core not in allowed:
        raise ValueError(f"core {core} is not one this process may run on: {sorted(allowed)}")
    os.sched_setaffinity(0, {core})
    try:
        yield
    finally:
        os.sched_setaffinity(0, allowed)


def run_libcosim(ssp, step_size, stop_time, outputs, output_interval, start_values=None,
                 one_core=False, workers=None):
    """Runs the SSP with libcosim's fixed-step algorithm at `step_size`; samples
    `outputs` every `output_interval`, a multiple of `step_size`. Returns the rows and
    the wall time of the simulation.

    `workers` is the number of libcosim's worker threads; None takes the SSP's
    `numWorkerThreads`, and where it names none libcosim's default pool (one thread on
    this project's two cores).
    `vehicle.ssp` names 0: libcosim then steps the FMUs on the calling thread. Its pool
    (libcosim 0.10, in libcosimpy 0.0.6) runs one task at a time under the lock of its
    queue, its workers waiting for work by spinning, and the master's thread spins
    until the queue is empty: the FMUs' steps never run side by side, and every
    communication step hands each FMU to a thread that competes for the same cores. At
    1 ms on this project's two cores the default pool made the wagon 3.1 to 3.7 times
    slower than no workers at all, with the same results bit for bit (BENCHMARKS.md).

    `one_core` runs the master's thread and any workers on one core (`on_one_core`):
    True, the core the caller runs on; a number, that core.

    The outputs are read from a time-series observer of just those variables. A
    last-value observer would have libcosim get every variable of every FMU at every
    step: at 1 ms that took a third of the wagon's time (docs/vehicle.md)."""
    if one_core is False or one_core is None:
        pinned = contextlib.nullcontext()
    elif one_core is True:
        pinned = on_one_core()
    elif isinstance(one_core, numbers.Integral):
        pinned = on_one_core(int(one_core))
    else:
        raise ValueError(f"one_core {one_core!r} is neither True, False nor a core number")
    if workers is not None and (not isinstance(workers, numbers.Integral) or workers < 0):
        raise ValueError(f"workers {workers!r} is not a whole number >= 0 (None: the SSP's)")
    with pinned:
        return _run_libcosim(ssp, step_size, stop_time, outputs, output_interval, start_values,
                             workers)


def libcosim_seconds(ns):
    """The decimal seconds that libcosim reads as `ns` nanoseconds. It converts a step
    given in seconds by truncating seconds × 1e9 (2.47e-07 s would be 246 ns), so where
    the nearest double falls short the next one up is taken."""
    seconds = ns / 1e9
    while int(seconds * 1e9) < ns:
        seconds = math.nextafter(seconds, math.inf)
    return repr(seconds)


ALGORITHM_TAG = re.compile(r"<(?P<name>(?:[A-Za-z_][\w.-]*:)?FixedStepAlgorithm)(?=[\s/>])[^>]*?(?P<end>/?)>")


def with_fixed_step(ssd_path, text, step_ns, workers):
    """The SSD `text` with its osp:FixedStepAlgorithm's baseStepSize set to the step of
    `step_ns` nanoseconds and, unless `workers` is None, its numWorkerThreads to
    `workers`; its other attributes and every other byte as they were (checked by
    reading the result back)."""
    tags = list(ALGORITHM_TAG.finditer(text))
    algorithms = fixed_step_algorithms(ET.fromstring(text))
    if len(tags) != 1 or len(algorithms) != 1:
        raise WiringError(f"{ssd_path}: {len(algorithms)} osp:FixedStepAlgorithm elements and "
                          f"{len(tags)} tags of that name in its text; the step goes into exactly one")
    attributes = dict(algorithms[0].attrib)
    if any(name.startswith("{") for name in attributes):
        raise WiringError(f"{ssd_path}: osp:FixedStepAlgorithm has attributes in a namespace "
                          f"({', '.join(attributes)}); libcosim reads plain ones")
    attributes["baseStepSize"] = libcosim_seconds(step_ns)
    if workers is not None:
        attributes["numWorkerThreads"] = str(workers)
    tag = tags[0]
    rewritten = (f"<{tag['name']}" + "".join(f" {k}={quoteattr(v)}" for k, v in attributes.items())
                 + f"{tag['end']}>")
    result = text[:tag.start()] + rewritten + text[tag.end():]
    try:
        written = [dict(a.attrib) for a in fixed_step_algorithms(ET.fromstring(result))]
    except ET.ParseError:
        written = None
    if written != [attributes]:
        raise WiringError(f"{ssd_path}: its osp:FixedStepAlgorithm could not be rewritten "
                          f"(its tag in the text: {tag.group(0)!r})")
    return result


def mirror(system, folder):
    """`folder` made to stand for the SSP's folder: a link to each of its entries but the
    SSD, which the caller writes. The FMUs stay where they are (an SSP folder may hold
    more than them); a component whose source lies outside the folder is refused, as
    it would not be found from the mirror."""
    inside = system.directory.resolve()
    for component in system.components.values():
        if not component.path.resolve().is_relative_to(inside):
            raise WiringError(f"component '{component.name}': its source {component.source} lies "
                              f"outside the SSP's folder {system.directory}; libcosim is given the "
                              "SSP with its step written in, beside the folder's own entries")
    folder.mkdir()
    for entry in system.directory.iterdir():
        if entry.name != "SystemStructure.ssd":
            (folder / entry.name).symlink_to(entry.resolve(), target_is_directory=entry.is_dir())
    return folder


@contextlib.contextmanager
def libcosim_execution(system, step_size, workers=None):
    """A libcosim execution of the system read by `read_system`, at `step_size` with
    `workers` worker threads (None: the SSP's). libcosimpy's own step argument would
    make libcosim build a new algorithm with its default pool and drop the SSP's: the
    step goes into the SSP's osp:FixedStepAlgorithm instead, in the SSD of a `mirror` of
    its folder. An SSP that names none runs with libcosim's default algorithm."""
    from libcosimpy.CosimExecution import CosimExecution

    step_ns = nanoseconds(step_size, "communication step")
    with tempfile.TemporaryDirectory(prefix="wagon-libcosim-") as scratch:
        if system.has_algorithm:
            folder = mirror(system, pathlib.Path(scratch) / "ssp")
            ssd = folder / "SystemStructure.ssd"
            try:
                text = (system.directory / "SystemStructure.ssd").read_text(encoding="utf-8")
            except UnicodeDecodeError as e:
                raise WiringError(f"{system.ssp}: its SystemStructure.ssd is not UTF-8 ({e}); "
                                  "the step is written into it as UTF-8") from None
            ssd.write_text(with_fixed_step(system.ssp, text, step_ns, workers), encoding="utf-8")
            create = functools.partial(CosimExecution.from_ssp_file, str(folder))
        elif workers is None:
            create = functools.partial(CosimExecution.from_ssp_file, str(system.directory),
                                       step_size=step_ns)
        else:
            raise WiringError(f"{system.ssp}: names no osp:FixedStepAlgorithm, where libcosim "
                              f"reads its number of worker threads ({workers} asked for)")
        try:
            execution = create()
        except AssertionError:
            execution = None
        if execution is None:
            from libcosimpy._internal import get_last_error_message
            raise WiringError(f"libcosim could not load {system.ssp}: {get_last_error_message()}")
        yield execution


def _run_libcosim(ssp, step_size, stop_time, outputs, output_interval, start_values, workers):
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    steps_per_sample = steps_per_output(output_interval, step_size)
    last_step = whole_multiple(stop_time, step_size, "stop time", "communication step")
    if stop_time < output_interval:
        raise ValueError(f"stop time {stop_time} s is shorter than the output interval "
                         f"{output_interval} s")
    # libcosim counts time in integer nanoseconds.
    step_ns = nanoseconds(step_size, "communication step")
    log_output_level(CosimLogLevel.WARNING)
    # libcosim's own errors do not name the variable: check first.
    system = read_system(ssp)
    sampled = [(name, *real_output(system, name)) for name in outputs]
    starts = start_values_of(system, start_values)
    with libcosim_execution(system, step_size, workers) as execution:
        return _simulate(execution, step_size, step_ns, last_step, steps_per_sample, sampled,
                         starts)


# Communication steps of libcosim's samples read at a time (`_simulate`).
OBSERVED_STEPS = 1000


def _simulate(execution, step_size, step_ns, last_step, steps_per_sample, sampled, starts):
    """`_run_libcosim`'s run of the execution; `sampled` are (name, element, vr)."""
    import time

    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimObserver import CosimObserver

    def sampled_steps():
        """The communication steps sampled after the first; the stop time closes the
        series where the interval does not land on it."""
        yield from range(steps_per_sample, last_step + 1, steps_per_sample)
        if last_step % steps_per_sample:
            yield last_step

    # libcosim's variable references are the FMUs' value references.
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    setters = {"Real": execution.real_initial_value, "Integer": execution.integer_initial_value,
               "Boolean": execution.boolean_initial_value, "String": execution.string_initial_value}
    for element, values in starts.items():
        for kind, vr, value in values:
            setters[kind](index[element], vr, value)
    # The observer keeps the last samples of every step; they are read a stretch of up
    # to OBSERVED_STEPS steps at a time, one call per output. Read a sample at a time,
    # as before, 17 outputs every 2 ms took four times the simulation itself.
    observer = CosimObserver.create_time_series(buffer_size=OBSERVED_STEPS + steps_per_sample + 4)
    execution.add_observer(observer)
    for _, element, vr in sampled:
        observer.start_time_series(index[element], vr, CosimVariableType.REAL)

    def read(steps):
        """The rows of `steps`, consecutive sampled steps, from one read per output of
        the observer's samples from the first of them to the last."""
        first = steps[0]
        columns = [[step * step_size for step in steps]]
        for name, element, vr in sampled:
            # One more asked for than read: libcosimpy drops a sample numbered 0 from its
            # count as if it were missing, and keeps it when a later one follows.
            _, numbers, values = observer.time_series_real_samples(
                index[element], vr, from_step=first, sample_count=steps[-1] - first + 2)
            column = []
            for step in steps:
                k = step - first
                if k >= len(numbers) or numbers[k] != step:
                    raise RuntimeError(f"libcosim: no sample of {name} at step {step} "
                                       f"(t = {step * step_size} s): got steps {first} to "
                                       f"{numbers[-1] if numbers else None}")
                column.append(values[k])
            columns.append(column)
        return [list(row) for row in zip(*columns)]

    targets = list(sampled_steps())
    rows = []
    start = time.perf_counter()
    i = 0
    while i < len(targets):
        j = i + 1
        while j < len(targets) and targets[j] - targets[i] < OBSERVED_STEPS:
            j += 1
        until = targets[j - 1]
        if not execution.simulate_until(target_time=until * step_ns):
            # libcosim names the FMU that refused its step, not why (for that, the FMU's
            # own message, run the FMPy master). libcosimpy reads its last error message
            # with this function of its own and exports none.
            from libcosimpy._internal import get_last_error_message
            reached = execution.status().current_time * 1e-9
            raise StepError(f"libcosim stopped at t = {reached:.6g} s, before {until * step_size:.6g} s: "
                            f"{get_last_error_message()}")
        if not rows:
            # The initial values are observed when the execution initializes, that is
            # at its first step.
            rows += read([0])
        rows += read(targets[i:j])
        i = j
    return np.array(rows), time.perf_counter() - start
