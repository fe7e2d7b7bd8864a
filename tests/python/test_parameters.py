"""Every model parameter of the spec, through the FMU's C ABI: non-finite and
out-of-range values are refused with a message naming the parameter and the value, the
range's boundary is where the engine puts it, a valid value reads back exactly, and
during the run only the tunable one can change."""

import math

import pytest
from fmpy.fmi1 import FMICallException

from conftest import Slave

ERROR = 3
# The FMU's own settings; everything else that is a Real parameter is a constant of the
# spec's parameter table (bogie-model.md, "Parameters").
FMU_SETTINGS = {"ramp_acceleration", "ramp_start_time", "rel_tol", "abs_tol", "max_step",
                "curve_radius", "cant", "transition", "straight", "track_start"}
# Constants that may be zero (a distance, an absent damper, an unloaded frame); the
# others are masses, inertias, stiffnesses and moduli, which must be > 0 (spec:
# src/bogie/params.rs).
MAY_BE_ZERO = {"d1", "d2", "h1", "h2", "m_c", "D1", "D2", "D3", "Dm"}
SPEC_PARAMETERS = ["a", "b", "r0", "d1", "d2", "h1", "h2", "m_w", "I_wx", "I_wy", "I_wz", "m_f",
                   "I_fx", "I_fz", "m_c", "k1", "k2", "k3", "k4", "k5", "k6", "D1", "D2", "D3",
                   "Dm", "E", "nu", "mu", "g"]


def model_parameters(md):
    return [v.name for v in md.modelVariables
            if v.causality == "parameter" and v.type == "Real" and v.name not in FMU_SETTINGS
            and not v.name.endswith("_start")]


def test_the_fmu_has_exactly_the_spec_parameters(model):
    md, _ = model
    assert model_parameters(md) == SPEC_PARAMETERS


def refused(s, name, value, fragment):
    before = len(s.messages)
    with pytest.raises(FMICallException) as e:
        s.fmu.setReal([s.vr[name]], [value])
    assert e.value.status == ERROR
    logged = [m for _, _, m in s.messages[before:]]
    assert any(fragment in m for m in logged), (name, value, logged)


@pytest.mark.parametrize("name", SPEC_PARAMETERS)
def test_each_parameter_refuses_bad_values_and_keeps_good_ones(model, name):
    s = Slave(model)
    for bad in [math.nan, math.inf, -math.inf]:
        refused(s, name, bad, f"{name} = ")
    refused(s, name, -1.0, f"fmi2SetReal: {name} = -1 must")
    if name == "nu":
        refused(s, name, 0.0, "nu = 0 must lie in (0, 0.5)")
        refused(s, name, 0.5, "nu = 0.5 must lie in (0, 0.5)")
        good = 0.3
    elif name in MAY_BE_ZERO:
        s.fmu.setReal([s.vr[name]], [0.0])  # the boundary is allowed
        good = 0.0
    else:
        refused(s, name, 0.0, f"{name} = 0 must be > 0")
        good = None
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    start = s.real(name)
    if good is None:
        # r0 must fit the table's wheel (README): 10 % more would lift the wheels off
        # the rails, which initialization refuses; 0.1 % is within the warning's 1 mm.
        good = (1.001 if name == "r0" else 1.1) * start
    s.fmu.setReal([s.vr[name]], [good])
    assert s.real(name) == good
    s.fmu.exitInitializationMode()
    # Only mu is tunable; every other constant is fixed once the run has started.
    md = s.md
    variability = next(v.variability for v in md.modelVariables if v.name == name)
    if variability == "tunable":
        s.fmu.setReal([s.vr[name]], [0.9 * good])
        assert s.real(name) == 0.9 * good
    else:
        refused(s, name, good, f"'{name}' (Parameter Fixed) cannot be set in state StepComplete")
    s.close()
