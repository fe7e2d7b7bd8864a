"""`FmpyMaster`: a plain FMPy master loop over the system's FMUs, Jacobi style, with the
inputs held or extrapolated over each communication step (see the package's text)."""

import ctypes
import shutil
from dataclasses import dataclass

import fmpy
import numpy as np
from fmpy import extract
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2Integer, fmi2Real, fmi2True, fmi2ValueReference)
from fmpy.logging import addLoggerProxy
from tqdm import tqdm

from .errors import StepError, WiringError
from .grid import steps_per_output, whole_multiple
from .ssp import real_output, start_value, start_values_of


class Fmi3Slave:
    """An FMI 3.0 FMU behind the FMI 2.0 calls the master makes: FMPy's FMU3Slave with
    the setup's times passed to fmi3EnterInitializationMode, the getters and setters
    by their FMI 3.0 names (nValues = nvr: every variable is a scalar), and fmi3DoStep,
    whose discard and terminateSimulation end the run as fmi2DoStep's would. FMI 3.0 has
    no input derivatives: the master holds inputs over a step."""

    def __init__(self, **kwargs):
        from fmpy.fmi3 import FMU3Slave
        self.fmu = FMU3Slave(**kwargs)
        self.instanceName = kwargs["instanceName"]
        self.start_time = 0.0

    @property
    def component(self):
        return self.fmu.component

    def instantiate(self, log):
        name = self.instanceName.encode()
        self.fmu.instantiate(logMessage=lambda env, status, category, message: log(
            None, name, status, category, message))

    def setupExperiment(self, startTime=0.0):
        self.start_time = startTime

    def enterInitializationMode(self):
        self.fmu.enterInitializationMode(startTime=self.start_time)

    def exitInitializationMode(self):
        self.fmu.exitInitializationMode()

    def setReal(self, vrs, values):
        self.fmu.setFloat64(vrs, values)

    def setInteger(self, vrs, values):
        self.fmu.setInt32(vrs, values)

    def setBoolean(self, vrs, values):
        self.fmu.setBoolean(vrs, values)

    def setString(self, vrs, values):
        self.fmu.setString(vrs, values)

    def getReal(self, vrs):
        return self.fmu.getFloat64(vrs)

    def fmi2GetReal(self, component, vrs, n, values):
        self.fmu.fmi3GetFloat64(component, vrs, n, values, n)

    def fmi2SetReal(self, component, vrs, n, values):
        self.fmu.fmi3SetFloat64(component, vrs, n, values, n)

    def fmi2DoStep(self, component, t, h, no_prior_state):
        self.fmu.doStep(t, h)

    def terminate(self):
        self.fmu.terminate()

    def freeInstance(self):
        self.fmu.freeInstance()

    def freeLibrary(self):
        self.fmu.freeLibrary()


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
        n = len(vrs)
        return cls(slave, n, (fmi2ValueReference * n)(*vrs), (fmi2Real * n)(), (fmi2Real * n)(),
                   (fmi2Integer * n)(*[1] * n), list(connections))


class FmpyMaster:
    """A plain FMPy master loop over the system's FMUs (see the module's text)."""

    def __init__(self, system, start_values=None, extrapolate=False):
        self.system = system
        self.extrapolate = extrapolate
        self.slaves = {}
        self.messages = []
        self.unzipped = []

        def log(env, instance, status, category, message):
            self.messages.append((instance.decode(), status, message.decode(errors="replace")))

        self.log = log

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

        md = component.model_description
        fmi3 = md.fmiVersion.startswith("3.")
        if fmi3 and self.extrapolate:
            raise WiringError(f"component '{name}': {component.source} is an FMI 3.0 FMU, which "
                              "takes no input derivatives; run it with the inputs held")
        unzipped = extract(str(component.path))
        self.unzipped.append(unzipped)
        try:
            slave = (Fmi3Slave if fmi3 else FMU2Slave)(
                guid=md.guid, unzipDirectory=unzipped,
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        except Exception as e:  # FMPy's, for a library the system cannot load
            raise WiringError(f"component '{name}': {component.source} cannot be loaded ({e})") from None
        try:
            if fmi3:
                slave.instantiate(self.log)
            else:
                slave.instantiate(callbacks=self.callbacks)
        except Exception:  # FMPy's, for an instantiation that returns NULL
            slave.freeLibrary()
            said = [m for instance, _, m in self.messages if instance == name]
            call = "fmi3InstantiateCoSimulation" if fmi3 else "fmi2Instantiate"
            raise WiringError(f"component '{name}': {call} of {component.source} failed: "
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
        try:
            slave.fmi2DoStep(slave.component, t, h, fmi2True)
        except FMICallException as e:
            call = "fmi3DoStep" if isinstance(slave, Fmi3Slave) else "fmi2DoStep"
            raise self.refused(name, f"{call} from t = {t:.6g} s", e) from None

    def close(self):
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
