"""The ramp estimate of v_C through the FMU agrees with the engine's (issue: within
0.5 m/s with the same settings)."""

import importlib.util

from conftest import ROOT


def load_ramp_test():
    spec = importlib.util.spec_from_file_location("ramp_test", ROOT / "scripts" / "ramp_test.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_fmu_ramp_estimate_agrees_with_the_engine(fmu_path, bogie_cli, reference_table):
    ramp = load_ramp_test()
    estimate, result = ramp.fmu_ramp(fmu_path, table=reference_table)
    engine = ramp.engine_ramp(reference_table)
    print(f"ramp estimate of v_C: FMU {estimate:.3f} m/s, engine {engine:.3f} m/s")
    assert abs(estimate - engine) < 0.5
    # The speed input really was the ramp: held, then falling at 3 m/s².
    v, t = result["V_actual"], result["time"]
    assert abs(float(v[t <= 15.0].min()) - 135.0) < 1e-9
    k = t.searchsorted(25.0)
    assert abs(v[k] - (135.0 - 3.0 * (t[k] - 15.0))) < 0.02
