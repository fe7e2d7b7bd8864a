"""The wagon as a co-simulation (docs/vehicle.md): `vehicle.ssp` (SSP 1.0: two
CooperriderBogie FMUs and the CarBody FMU wired at their car-body ports) read, checked
and run by libcosim or by a plain FMPy master loop. Modules: `ssp` (reading and checking
the system), `grid` (the communication grid), `fmpy_master`, `libcosim` (the two
masters), `errors`. This package's namespace holds what `ssp`, `grid` and `errors`
define; the masters are imported from their modules, so that reading an SSP loads
neither FMPy's nor libcosim's libraries.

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

`track_start_values` gives the start values that put the wagon on a curve or a track
file: the same track for the three FMUs, each bogie at ±l from the car body, the
bogies' share of the car body's centrifugal load off (the car-body FMU has it).

Both masters take every start value and sampled output by the type its FMU declares.
FMI numbers value references per type (the bogie's Integer max_internal_steps and its
Real r0 are both 3), so a value of another type is refused by name, never converted.
"""

from .errors import StepError, WiringError
from .grid import MAX_POINTS, nanoseconds, steps_per_output, whole_multiple
from .ssp import (NS, OSP, Component, Connection, System, experiment_times, fixed_step_algorithms, model_description_of,
                  number_or_nan, read_system, real_output, start_value, start_values_of, unpack)
from .track import track_start_values


__all__ = ["MAX_POINTS", "NS", "OSP", "Component", "Connection", "StepError", "System", "WiringError",
           "experiment_times", "fixed_step_algorithms", "model_description_of", "nanoseconds", "number_or_nan",
           "read_system", "real_output", "start_value", "start_values_of", "steps_per_output",
           "track_start_values", "unpack", "whole_multiple"]
