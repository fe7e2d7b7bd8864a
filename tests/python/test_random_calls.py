"""Both FMUs driven by random sequences of FMI calls, as a careless or hostile master
might make them: any call in any state, with arguments drawn from good and bad values,
through FMI 2.0's functions and, by the same machine, through FMI 3.0's (`Fmi3Names`).

Hypothesis's stateful testing draws the sequences (and, when a property fails, shrinks
the sequence to the shortest one that still fails). The properties are those the FMU
promises to every master, whatever it does:
- no call unwinds a panic (the C layer catches it and logs "internal error": a bug);
- every status is one of FMI's five, and none is fmi2Fatal (no call of ours ever leaves
  an instance unusable: fmi2Reset always recovers);
- every fmi2Error and fmi2Discard of a live instance says why in the master's logger;
- an fmi2GetReal that succeeds returns finite numbers only;
- an FMU state that was freed, or made by another instance, is refused, and so is a
  serialized state cut short, lengthened or empty;
- fmi2Reset succeeds in every state, and a master's initialization and first step after
  it succeed too.

The draws are derandomised, so that CI runs the same sequences every time; a developer
can explore further with BOGIE_RANDOM_CALLS_EXAMPLES=2000 (and a fresh seed each run
with BOGIE_RANDOM_CALLS_RANDOMIZE=1)."""

import ctypes
import math
import os

import pytest
from fmpy.fmi1 import FMICallException
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule, run_state_machine_as_test

from conftest import Slave
from test_fmi3 import Slave3

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
UNKNOWN_REFERENCE = 987654
CATEGORIES = ["logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logAll"]
# Steps small enough that a sequence of forty calls stays quick at any speed the FMU takes.
STEPS = [1e-4, 1e-3, 4e-3, 0.02]
BAD_STEPS = [0.0, -1e-3, math.nan, math.inf, 1e12]
BUDGET, BUDGET_STEPS = "max_internal_steps", 5000
# A well-behaved master's initialization, call by call.
INITIALIZATION = [("setupExperiment", (None, 0.0, None)), ("enterInitializationMode", ()),
                  ("exitInitializationMode", ())]
SPECIAL = [0.0, -1.0, math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324]

EXAMPLES = int(os.environ.get("BOGIE_RANDOM_CALLS_EXAMPLES", "100"))
SETTINGS = settings(max_examples=EXAMPLES, stateful_step_count=40, deadline=None, database=None,
                    derandomize=os.environ.get("BOGIE_RANDOM_CALLS_RANDOMIZE") != "1",
                    suppress_health_check=[HealthCheck.too_slow])


def status_of(call, *args):
    """Calls one FMPy wrapper and returns the FMI status it saw (and the call's result)."""
    try:
        return OK, call(*args)
    except FMICallException as e:
        return e.status, None


class Fmi3Names:
    """FMPy's FMU3Slave behind the FMI 2.0 names the machine calls. FMI 3.0 passes
    fmi2SetupExperiment's arguments to fmi3EnterInitializationMode, so they are kept
    until then; the calls FMI 3.0 does not have become FMI 3.0 calls this FMU refuses
    (fmi2CancelStep: fmi3EnterEventMode; fmi2SetRealInputDerivatives:
    fmi3GetOutputDerivatives), and fmi2GetBooleanStatus, asked after every call, reads
    the independent variable `time`, which is answered or refused likewise."""

    def __init__(self, fmu, time_reference):
        self.fmu3, self.time_reference = fmu, time_reference
        self.setup = (None, 0.0, None)

    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        self.setup = (tolerance, startTime, stopTime)

    def enterInitializationMode(self):
        return self.fmu3.enterInitializationMode(*self.setup)

    def cancelStep(self):
        return self.fmu3.enterEventMode()

    def setRealInputDerivatives(self, vrs, orders, values):
        return self.fmu3.getOutputDerivatives(vrs, orders)

    def getBooleanStatus(self, kind):
        return self.fmu3.getFloat64([self.time_reference])

    def __getattr__(self, method):
        renamed = {"setReal": "setFloat64", "getReal": "getFloat64", "setInteger": "setInt32",
                   "getInteger": "getInt32", "getFMUstate": "getFMUState",
                   "setFMUstate": "setFMUState", "freeFMUstate": "freeFMUState",
                   "serializeFMUstate": "serializeFMUState",
                   "deSerializeFMUstate": "deserializeFMUState"}
        return getattr(self.fmu3, renamed.get(method, method))


def fmi3_slave(fmi3_model):
    """A maker of Slaves (as conftest's) driven through FMI 3.0's functions."""

    class Fmi3Slave(Slave3):
        def __init__(self, model, name, logging=False):
            super().__init__(fmi3_model, name=name)
            self.fmu3 = self.fmu
            self.fmu = Fmi3Names(self.fmu3, self.vr["time"])

        def start(self):
            self.fmu3.enterInitializationMode()
            self.fmu3.exitInitializationMode()
            return self

        def close(self):
            self.fmu3.freeInstance()

    return Fmi3Slave


def machine_for(model, name, slave_class=Slave):
    """The machine over `model`'s variables (its FMI 2.0 description: the FMI 3.0 one
    has the same value references), with instances made by `slave_class`."""
    Slave = slave_class  # noqa: N806
    md = model[0]
    variables = {v.type: [] for v in md.modelVariables}
    for v in md.modelVariables:
        variables[v.type].append(v)
    reals = variables.get("Real", [])
    inputs = [v for v in reals if v.causality == "input"]

    def reference_among(chosen):
        """A value reference of one of `chosen`, or one the FMU does not have."""
        return st.sampled_from([v.valueReference for v in chosen] + [UNKNOWN_REFERENCE])

    boolean_reference, integer_reference, string_reference = (
        reference_among(variables.get(kind, [])) for kind in ("Boolean", "Integer", "String"))
    input_reference = reference_among(inputs)

    def real_values(v):
        start = float(v.start) if v.start is not None else 0.0
        good = [start, start * 0.5 + 1e-3, start * 2.0 + 1e-3, start * 1e6, start * 1e-6]
        return st.one_of(st.sampled_from(good), st.sampled_from(SPECIAL))

    # Mostly the variables a master may set, so that accepted values reach the model.
    settable = [v for v in reals if v.causality in ("parameter", "input")]
    real_variable = st.one_of(st.sampled_from(settable), st.sampled_from(settable), st.sampled_from(reals))
    reference_of = reference_among(reals)

    class RandomCalls(RuleBasedStateMachine):
        """One instance of the FMU and the master's bookkeeping: the time it believes
        the FMU is at, and the FMU states it holds."""

        @initialize(started=st.sampled_from([True, True, True, False]), data=st.data())
        def instantiate(self, started=False, data=None):
            """Most sequences start from a well-behaved master's initialization, after
            setting a few variables, so that the calls reach the step mode, where the
            model runs with what it accepted, and not only the refusals of the
            instantiated state."""
            self.slave = Slave(model, name=name, logging=False)
            self.time = 0.0
            self.states = []  # (pointer, time) of states not yet freed
            self.freed = []
            self.muted = set()  # categories the master has switched off by name
            self.limit_the_step_budget()
            if started:
                for _ in range(data.draw(st.integers(0, 4))):
                    v = data.draw(st.sampled_from(settable))
                    self.call("setReal", [v.valueReference], [data.draw(real_values(v))])
                self.initialize_properly()

        def limit_the_step_budget(self):
            """A step the internal-step budget ends (fmi2Discard, e.g. a step of 1e12 s)
            then costs milliseconds, not the second of the default 500 000 steps."""
            if BUDGET in self.slave.vr:
                status, _ = self.call("setInteger", [self.slave.vr[BUDGET]], [BUDGET_STEPS])
                assert status == OK

        @rule()
        def initialize_properly(self):
            for method, args in INITIALIZATION:
                status, _ = self.call(method, *args)
                if status != OK:
                    return
            self.time = 0.0

        @rule(count=st.integers(1, 30), h=st.sampled_from(STEPS))
        def advance(self, count, h):
            """Steps as a master does, until one is refused."""
            for _ in range(count):
                status, _ = self.call("doStep", self.time, h)
                if status not in (OK, WARNING):
                    return
                self.time += h

        def teardown(self):
            for slave in ("slave", "other"):
                if hasattr(self, slave):
                    getattr(self, slave).close()

        def call(self, method, *args):
            before = len(self.slave.messages)
            status, result = status_of(getattr(self.slave.fmu, method), *args)
            assert status in (OK, WARNING, DISCARD, ERROR), f"{method}{args} returned status {status}"
            new = self.slave.messages[before:]
            panics = [m for _, _, m in new if "internal error" in m]
            assert not panics, f"{method}{args} panicked: {panics}"
            category = {DISCARD: "logStatusDiscard", ERROR: "logStatusError"}.get(status)
            if category and category not in self.muted:
                assert new, f"{method}{args} returned status {status} and logged nothing"
            return status, result

        # --- the calling sequence --------------------------------------------------

        @rule(tolerance=st.sampled_from([None, 1e-6, 1e-9, 0.0, -1.0, math.nan, math.inf]),
              start=st.sampled_from([0.0, 1.0, math.nan]),
              stop=st.sampled_from([None, 1.0, 100.0, 0.0, math.nan]))
        def setup_experiment(self, tolerance, start, stop):
            status, _ = self.call("setupExperiment", tolerance, start, stop)
            if status == OK:
                self.time = start

        @rule()
        def enter_initialization_mode(self):
            self.call("enterInitializationMode")

        @rule()
        def exit_initialization_mode(self):
            self.call("exitInitializationMode")

        @rule(h=st.sampled_from(STEPS + BAD_STEPS), off_time=st.sampled_from([0.0, 0.0, 0.0, 0.5, math.nan]))
        def do_step(self, h, off_time):
            status, _ = self.call("doStep", self.time + off_time, h)
            if status in (OK, WARNING):
                self.time += h

        @rule()
        def terminate(self):
            self.call("terminate")

        @rule(then_start=st.booleans())
        def reset(self, then_start):
            """fmi2Reset recovers from any state: it succeeds, and so do a master's
            initialization and first step after it, whatever was set before."""
            status, _ = self.call("reset")
            assert status == OK, "fmi2Reset refused"
            self.time = 0.0
            self.limit_the_step_budget()
            if then_start:
                for method, args in INITIALIZATION + [("doStep", (0.0, 1e-3))]:
                    status, _ = self.call(method, *args)
                    assert status == OK, f"{method} after fmi2Reset returned status {status}"
                self.time = 1e-3

        @rule()
        def cancel_step(self):
            self.call("cancelStep")

        @rule()
        def instantiate_again(self):
            """Frees the instance (with its states) and makes a new one."""
            self.slave.close()
            self.instantiate()

        # --- variables -------------------------------------------------------------

        @rule(data=st.data(), count=st.integers(1, 3))
        def set_real(self, data, count):
            chosen = [data.draw(real_variable) for _ in range(count)]
            values = [data.draw(real_values(v)) for v in chosen]
            self.call("setReal", [v.valueReference for v in chosen], values)

        @rule(reference=reference_of, value=st.sampled_from([0.0, 1.0, math.nan]))
        def set_real_by_reference(self, reference, value):
            self.call("setReal", [reference], [value])

        @rule(references=st.lists(reference_of, min_size=1, max_size=4))
        def get_real(self, references):
            status, values = self.call("getReal", references)
            if status == OK:
                assert all(math.isfinite(x) for x in values), dict(zip(references, values))

        @rule(data=st.data(), value=st.booleans())
        def set_boolean(self, data, value):
            reference = data.draw(boolean_reference)
            self.call("setBoolean", [reference], [value])
            self.call("getBoolean", [reference])

        # Not 2**31 - 1: a budget the master sets that high lets a step of 1e12 s run for
        # hours, as asked.
        @rule(data=st.data(), value=st.sampled_from([0, 1, -1, 100, BUDGET_STEPS]))
        def set_integer(self, data, value):
            reference = data.draw(integer_reference)
            self.call("setInteger", [reference], [value])
            self.call("getInteger", [reference])

        @rule(data=st.data(), text=st.sampled_from(["", "rsgeo.dat", "no/such/table.dat", "dopri5", "tsit5",
                                                     "ros34pw2", "nonsense", "\u00e9\u00e8", "x" * 5000]))
        def set_string(self, data, text):
            reference = data.draw(string_reference)
            self.call("setString", [reference], [text])
            self.call("getString", [reference])

        @rule(data=st.data(), order=st.sampled_from([1, 1, 0, 2]),
              value=st.sampled_from([0.0, 1.0, -5.0, math.nan, math.inf]))
        def set_input_derivative(self, data, order, value):
            reference = data.draw(input_reference)
            self.call("setRealInputDerivatives", [reference], [order], [value])

        @rule(on=st.booleans(), categories=st.lists(st.sampled_from(CATEGORIES + ["noSuchCategory"]),
                                                     max_size=2, unique=True))
        def set_debug_logging(self, on, categories):
            status, _ = self.call("setDebugLogging", on, categories)
            # Without names, warnings, discards and errors stay on (the FMU's rule: a
            # failure is never silent unless the master names its category).
            if status == OK and not categories:
                self.muted.clear()
            elif status == OK:
                self.muted = self.muted - set(categories) if on else self.muted | set(categories)

        # --- FMU states -------------------------------------------------------------

        @rule()
        def get_state(self):
            status, state = self.call("getFMUstate")
            if status == OK:
                self.states.append((state, self.time))

        @rule(data=st.data())
        def set_state(self, data):
            if not self.states:
                return
            state, time = data.draw(st.sampled_from(self.states))
            status, _ = self.call("setFMUstate", state)
            if status == OK:
                self.time = time

        @rule(data=st.data())
        def free_state(self, data):
            if not self.states:
                return
            entry = data.draw(st.sampled_from(self.states))
            # FMPy's freeFMUstate sets the pointer it passes to NULL, as the standard asks
            # of the FMU; a copy keeps the address that was freed.
            address = ctypes.c_void_p(entry[0].value)
            status, _ = self.call("freeFMUstate", entry[0])
            assert status == OK, "a state of this instance is freed"
            assert entry[0].value is None, "fmi2FreeFMUstate sets the master's pointer to NULL"
            self.states.remove(entry)
            self.freed.append(address)

        @rule(data=st.data())
        def use_a_freed_state(self, data):
            """A state already freed is refused, by fmi2SetFMUstate and fmi2FreeFMUstate."""
            if not self.freed:
                return
            state = data.draw(st.sampled_from(self.freed))
            method = data.draw(st.sampled_from(["setFMUstate", "freeFMUstate"]))
            if any(live.value == state.value for live, _ in self.states):
                return  # a newer state took that address: it is live again
            status, _ = self.call(method, state)
            assert status == ERROR, f"{method} accepted a freed state"

        @rule()
        def use_another_instances_state(self):
            """A state made by another instance of the same FMU is refused."""
            if not hasattr(self, "other"):
                self.other = Slave(model, name=f"{name}_other").start()
            state = self.other.fmu.getFMUstate()
            for method in ("setFMUstate", "freeFMUstate"):
                status, _ = self.call(method, state)
                assert status == ERROR, f"{method} accepted another instance's state"
            self.other.fmu.freeFMUstate(state)

        @rule(data=st.data(), damage=st.sampled_from(["none", "truncate", "flip", "empty", "extend"]))
        def serialize_and_restore(self, data, damage):
            if not self.states:
                return
            state, time = data.draw(st.sampled_from(self.states))
            status, serialized = self.call("serializeFMUstate", state)
            if status != OK:
                return
            raw = bytearray(serialized)
            if damage == "truncate":
                raw = raw[: data.draw(st.integers(0, max(len(raw) - 1, 0)))]
            elif damage == "flip" and raw:
                at = data.draw(st.integers(0, len(raw) - 1))
                raw[at] ^= 1 << data.draw(st.integers(0, 7))
            elif damage == "empty":
                raw = bytearray()
            elif damage == "extend":
                raw += b"\0" * 8
            status, restored = self.call("deSerializeFMUstate", bytes(raw))
            if damage in ("truncate", "empty", "extend"):
                assert status == ERROR, f"a {damage}d serialized state was accepted"
            if status == OK:
                self.states.append((restored, time))

        @invariant()
        def status_can_be_asked(self):
            # fmi2GetBooleanStatus(fmi2Terminated), asked after every call in whatever
            # state the instance is: answered or refused, with the properties of `call`.
            if hasattr(self, "slave"):
                self.call("getBooleanStatus", 3)

    return RandomCalls


def test_random_call_sequences_on_the_bogie(model):
    run_state_machine_as_test(machine_for(model, "bogie"), settings=SETTINGS)


def test_random_call_sequences_on_the_car_body(car_body_model):
    run_state_machine_as_test(machine_for(car_body_model, "car_body"), settings=SETTINGS)


def test_random_call_sequences_on_the_fmi3_bogie(model, fmi3_model):
    machine = machine_for(model, "bogie3", fmi3_slave(fmi3_model))
    run_state_machine_as_test(machine, settings=SETTINGS)


def test_random_call_sequences_on_the_fmi3_car_body(car_body_model, fmi3_car_body_model):
    machine = machine_for(car_body_model, "car_body3", fmi3_slave(fmi3_car_body_model))
    run_state_machine_as_test(machine, settings=SETTINGS)


class Dropping(list):
    """A message list that loses every message: a logger that hears nothing."""

    def append(self, record):
        pass


class Scripted:
    """A stand-in for FMPy's slave that returns the statuses and values it is given."""

    def __init__(self, status=OK, values=None, message=None):
        self.status, self.values, self.message = status, values, message
        self.messages = []
        self.fmu = self

    def __getattr__(self, method):
        def call(*args):
            if self.message:
                self.messages.append((self.status, "logStatusError", self.message))
            if self.status > WARNING:
                raise FMICallException(method, self.status)
            return self.values
        return call


def test_the_properties_can_fail(model):
    """The checks are not vacuous: an error that logs nothing, a status outside FMI's
    five, a caught panic and a non-finite output each fail them."""
    machine = machine_for(model, "bogie")()
    machine.instantiate()
    try:
        real = machine.slave
        real.messages = Dropping()
        with pytest.raises(AssertionError, match="logged nothing"):
            machine.call("doStep", 0.0, 0.1)  # not allowed before initialization
        real.messages = []
        machine.call("doStep", 0.0, 0.1)
        assert real.messages, "the same error, heard, passes"
        for fake, fragment in [(Scripted(status=5), "returned status 5"),
                               (Scripted(status=FATAL, message="x"), "returned status 4"),
                               (Scripted(status=ERROR, message="fmi2DoStep: internal error (boom)"), "panicked")]:
            machine.slave = fake
            with pytest.raises(AssertionError, match=fragment):
                machine.call("doStep", 0.0, 0.1)
        fake = Scripted(values=[0.0, math.nan])
        machine.slave = fake
        with pytest.raises(AssertionError, match="nan"):
            machine.get_real([1, 2])
    finally:
        machine.slave = real
        machine.teardown()
