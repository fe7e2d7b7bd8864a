"""The same FMU under a second, independent master: the Open Simulation Platform's
libcosim (libcosimpy), which integrates in nanosecond ticks and may step its slaves
from worker threads."""

import numpy as np

from conftest import STEP_SEQUENCE_BAR, Slave

LATERAL = ["front.y", "rear.y", "frame.y"]


def test_runs_under_libcosim_and_agrees_with_fmpy(fmu_path, model):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    md, _ = model
    vr = {v.name: v.valueReference for v in md.modelVariables}
    execution = CosimExecution.from_step_size(step_size=10_000_000)  # 0.01 s in ns
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="bogie"))
    execution.real_initial_value(index, vr["V"], 132.0)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    assert execution.simulate_until(target_time=3_000_000_000), "libcosim reported a failure"
    cosim = np.array(observer.last_real_values(index, [vr[n] for n in LATERAL]))
    steps = observer.last_integer_values(index, [vr["accepted_steps"]])[0]

    s = Slave(model).start(real={"V": 132.0})
    for k in range(300):
        s.fmu.doStep(k * 0.01, 0.01)
    fmpy_values = np.array(s.real(*LATERAL))
    s.close()
    assert np.abs(fmpy_values).max() > 1e-4, "the motion is not trivial"
    # Both masters step 0.01 s from 0 to 3 s, but libcosim's communication points come
    # from integer nanoseconds: they differ from k*0.01 in the last bits, so the last
    # internal step before each point differs and the step sequences part (measured on
    # the project's table: 1.6e-6 m; on the reference table 9e-10 m): two step sequences
    # at the same tolerance, within STEP_SEQUENCE_BAR.
    difference = np.abs(cosim - fmpy_values).max()
    print(f"libcosim vs FMPy after 3 s: {difference:.3e} m")
    assert difference < STEP_SEQUENCE_BAR, (cosim, fmpy_values)
    assert steps > 1000
