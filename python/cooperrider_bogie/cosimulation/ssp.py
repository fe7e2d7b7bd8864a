"""The SSP of the wagon read and checked (`read_system`): every connection joins an output
to an input of the same type and unit, every connector and parameter exists; the start
values and sampled outputs checked against the FMUs' declarations. A fault is a
`WiringError` naming the connection, the variable and the mismatch, before any FMU is
instantiated."""

import math
import numbers
import pathlib
import re
import shutil
import tempfile
import weakref
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field

import numpy as np

from .. import fmu_file
from .errors import WiringError


NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
# libcosim's annotations (its algorithm, in the DefaultExperiment).
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"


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
            if real is None or kind_of(variable) != "Real":
                raise WiringError(f"component '{name}': parameter '{pname}' needs an "
                                  f"ssv:{kind_of(variable)} value")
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
        if kind_of(source) != kind_of(sink):
            raise WiringError(f"{where}: type {kind_of(source)} into {kind_of(sink)}")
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
    if kind_of(variable) != "Real":
        raise WiringError(f"output '{name}' is {kind_of(variable)}; the masters sample Real "
                          "variables only")
    return element, variable.valueReference


# The FMI 3.0 types of the FMUs' variables, as the FMI 2.0 types they are (SSP's ssv:Real
# and the masters' getters and setters by FMI 2.0's names).
FMI2_KINDS = {"Float64": "Real", "Int32": "Integer"}


def kind_of(variable):
    """A variable's type in FMI 2.0's words, for an FMU of either standard."""
    return FMI2_KINDS.get(variable.type, variable.type)


def start_value(element, component, vname, value):
    """(type, value reference, value) of a start value for `element.vname`, checked
    against the variable's declared type: a value of another kind is refused by name,
    never converted (bool("false") is True, and a Real written to an Integer's value
    reference lands on another variable)."""
    variable = component.variables.get(vname)
    if variable is None:
        raise WiringError(f"start value for '{element}.{vname}': {component.source} has no "
                          "such variable")
    kind = kind_of(variable)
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
