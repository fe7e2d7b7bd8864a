"""Both FMUs as shipped run on a master's thread with a small stack: 64 KiB holds every
call of their whole life, with each integration method, the FMU states and the master's
logger called back on that thread. The deepest call, fmi2ExitInitializationMode, takes
about 36 KiB of it in the release build. The FMUs of before needed more than 64 KiB here
(80 KiB was enough): a master that gave its threads 64 KiB saw its process end by a
stack overflow.

Each life runs in a child process, so that an overflow, which ends the process by
SIGSEGV, is this test's failure with the child's output rather than the end of pytest."""

import json
import subprocess
import sys

STACK = 64 * 1024

# The child: FMPy's FMU2Slave with its default callbacks and every log category on, so
# that FMPy's logger, a Python function, runs on the small thread inside the FMU's calls.
LIFE = r"""
import json, sys, threading
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

stack, bogie, car_body = int(sys.argv[1]), sys.argv[2], sys.argv[3]

def open_slave(unzipped, name):
    md = read_model_description(unzipped)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate(loggingOn=True, callbacks=None)
    fmu.setDebugLogging(True, [])
    reals = [v.valueReference for v in md.modelVariables if v.type == "Real"]
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, reals, vr

def replay(fmu):
    state = fmu.getFMUstate()
    copy = fmu.deSerializeFMUstate(fmu.serializeFMUstate(state))
    fmu.setFMUstate(copy)
    fmu.freeFMUstate(copy)
    fmu.freeFMUstate(state)

def bogie_life(method):
    fmu, reals, vr = open_slave(bogie, "bogie-" + method)
    fmu.setupExperiment(startTime=0.0)
    fmu.setString([vr["integration_method"]], [method])
    fmu.setReal([vr["V"]], [135.0])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setRealInputDerivatives([vr["car_body.y"]], [1], [1e-3])
    t = 0.0
    for _ in range(20):
        fmu.doStep(t, 0.01)
        t += 0.01
    values = fmu.getReal(reals)
    replay(fmu)
    fmu.doStep(t, 0.01)
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 0.01)
    fmu.terminate()
    fmu.freeInstance()
    return len(values)

def car_body_life():
    fmu, reals, vr = open_slave(car_body, "car_body")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([vr["leading.F_y"]], [2e4])
    for k in range(20):
        fmu.doStep(k * 0.01, 0.01)
    values = fmu.getReal(reals)
    replay(fmu)
    fmu.terminate()
    fmu.freeInstance()
    return len(values)

done = {}

def life():
    for method in ("dopri5", "tsit5", "ros34pw2"):
        done[method] = bogie_life(method)
    done["car_body"] = car_body_life()

threading.stack_size(stack)
thread = threading.Thread(target=life)
thread.start()
thread.join()
print(json.dumps(done))
sys.exit(0 if len(done) == 4 else 1)
"""


def test_both_fmus_live_on_a_64_kib_thread_stack(model, car_body_model):
    (_, bogie), (_, car_body) = model, car_body_model
    child = subprocess.run([sys.executable, "-c", LIFE, str(STACK), bogie, car_body],
                           capture_output=True, text=True, timeout=300)
    assert child.returncode == 0, (
        f"the FMUs' life on a {STACK // 1024} KiB thread ended with status {child.returncode}"
        f" (-11: SIGSEGV, a stack overflow)\n{child.stdout}\n{child.stderr[-3000:]}")
    # Every life ran to its end and read every Real variable (the child's last line).
    done = json.loads(child.stdout.splitlines()[-1])
    reals = {name: sum(v.type == "Real" for v in md.modelVariables)
             for name, (md, _) in (("bogie", model), ("car_body", car_body_model))}
    assert done == {"dopri5": reals["bogie"], "tsit5": reals["bogie"], "ros34pw2": reals["bogie"],
                    "car_body": reals["car_body"]}, child.stdout[-2000:]
