"""FMI 2.0 admits one call at a time per instance. A master that breaks that rule (a second
thread calling into a busy instance, or its logger calling back while the instance logs)
gets fmi2Error and a message for the second call, never a race or a freed instance under
the first call's feet; the first call goes on, and the instance lives on."""

import ctypes
import threading

FMI2_OK, FMI2_ERROR = 0, 3


class Hooked(list):
    """A Slave's message list that runs `hook` on the first message containing `word`,
    in the thread and the moment the FMU logs it."""

    def __init__(self, word, hook):
        super().__init__()
        self.word, self.hook, self.fired = word, hook, False

    def append(self, message):
        super().append(message)
        if not self.fired and self.word in message[2]:
            self.fired = True
            self.hook()


def raw(slave, name):
    """The FMU's C function itself: its status, where FMPy's wrapper would raise."""
    return slave.fmu._functions[name]


def get_speed(slave):
    vr = (ctypes.c_uint * 1)(slave.vr["V"])
    value = (ctypes.c_double * 1)(-1.0)
    status = raw(slave, "fmi2GetReal")(slave.fmu.component, vr, 1, value)
    return status, value[0]


def refusals(slave, call):
    return [m for m in slave.errors() if m.startswith(f"{call}: refused")]


def set_bad_speed(slave):
    vr = (ctypes.c_uint * 1)(slave.vr["V"])
    value = (ctypes.c_double * 1)(float("nan"))
    return raw(slave, "fmi2SetReal")(slave.fmu.component, vr, 1, value)


def test_calls_from_within_the_logger_are_refused_and_the_first_call_goes_on(slave):
    s = slave()
    s.start(real={"V": 30.0})
    inner = {}

    def call_back_in():
        inner["get"] = get_speed(s)
        raw(s, "fmi2FreeInstance")(s.fmu.component)

    s.messages = Hooked("NaN", call_back_in)
    assert set_bad_speed(s) == FMI2_ERROR
    # The logger's calls were refused, each with a message, and the instance not freed.
    assert inner["get"] == (FMI2_ERROR, -1.0)
    assert len(refusals(s, "fmi2GetReal")) == 1, s.messages
    assert "one call at a time per instance" in refusals(s, "fmi2GetReal")[0]
    assert refusals(s, "fmi2FreeInstance") == [
        "fmi2FreeInstance: refused (the instance is not freed): another call on this instance "
        "is still running. FMI 2.0 admits one call at a time per instance: from one thread at "
        "a time, and none from within the logger while the instance logs"
    ]
    # The first call's own message is there, and the instance works on, its V unchanged.
    assert any("NaN" in m for m in s.errors())
    assert get_speed(s) == (FMI2_OK, 30.0)


def test_a_second_thread_is_refused_while_a_call_runs(slave):
    s = slave()
    s.start(real={"V": 30.0})
    done = threading.Event()
    second = {}

    def meanwhile():
        second["get"] = get_speed(s)
        raw(s, "fmi2FreeInstance")(s.fmu.component)
        done.set()

    def hold_the_first_call():
        # The first call is inside the FMU (it is logging) until the second thread's calls
        # have returned; ctypes lets both threads into the FMU at once.
        other = threading.Thread(target=meanwhile)
        other.start()
        assert done.wait(timeout=30), "the second thread's calls did not return"
        other.join()

    s.messages = Hooked("NaN", hold_the_first_call)
    assert set_bad_speed(s) == FMI2_ERROR
    assert second["get"] == (FMI2_ERROR, -1.0)
    assert len(refusals(s, "fmi2GetReal")) == 1, s.messages
    assert len(refusals(s, "fmi2FreeInstance")) == 1, s.messages
    assert get_speed(s) == (FMI2_OK, 30.0)
    # Now that no call runs, the instance is freed (and then refused as not live).
    raw(s, "fmi2FreeInstance")(s.fmu.component)
    s.closed = True
    assert get_speed(s)[0] == FMI2_ERROR
