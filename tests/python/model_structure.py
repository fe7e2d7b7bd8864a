"""What moves an FMU's outputs within zero time: each known (input or parameter) changed
alone, every output read again without a step. The measure the model structure's
`dependencies` are checked against (test_model_structure.py).

- At a communication point (`<Outputs>`): after a few steps, each input set to another
  value; the knowns of an output there are the inputs only.
- In initialization mode (`<InitialUnknowns>`): each input and each parameter (every
  one has initial="exact") set to another value before fmi2ExitInitializationMode.

An output "moves" when a bit of its value changes. Each known is set back afterwards and
the outputs are checked to be what they were, so one change cannot hide behind another.
A dependency can hide at a point where its factor is zero (the car body's yaw at its
bogies is l·ψ: with ψ = 0, l moves nothing), so each FMU is measured at its defaults and
at a generic point, every disturbance, start value and input away from zero."""

import pathlib
from dataclasses import dataclass, field

from conftest import PROJECT_TABLE, Slave


@dataclass
class Point:
    """An operating point: the start time and the values set before initialization;
    `unchanged` knows are left alone there (a combination the model refuses)."""
    name: str
    start_time: float = 0.0
    real: dict = field(default_factory=dict)
    string: dict = field(default_factory=dict)
    unchanged: tuple = ()


# Without a curve the curve's other parameters have no valid value but 0 (a cant with no
# curve is refused), and a track file excludes the curve's parameters.
NO_CURVE = ("cant", "transition", "straight", "track_start")

BOGIE_POINTS = [
    Point("defaults", unchanged=NO_CURVE),
    Point("generic", start_time=1.0, real={
        "front.y_start": 1e-3, "front.psi_start": 2e-4, "front.phi_start": 1e-4,
        "rear.y_start": -5e-4, "rear.psi_start": -1e-4, "rear.phi_start": 5e-5,
        "frame.y_start": 2e-4, "frame.psi_start": 1e-4, "frame.phi_start": -1e-4,
        "car_body.y": 1e-4, "car_body.y_dot": 1e-3, "car_body.z": -1e-4, "car_body.z_dot": 2e-3,
        "car_body.psi": 1e-5, "car_body.psi_dot": -1e-4, "car_body.phi": 2e-5, "car_body.phi_dot": 1e-4,
        "V": 120.0, "ramp_acceleration": -2.0, "ramp_start_time": 0.5,
    }, unchanged=NO_CURVE),
    # The quasi-static start solves for the heights and rolls: other parameters enter.
    Point("quasi-static", real={"front.psi_start": 2e-4, "rear.y_start": -5e-4},
          string={"initial_state": "quasi-static"}, unchanged=("contact_forces",) + NO_CURVE),
    # In the transition into a curve, where every track parameter moves the start and
    # the track's outputs.
    Point("curve", real={"V": 30.0, "curve_radius": 600.0, "cant": 0.05, "straight": 10.0,
                         "transition": 40.0, "track_start": 30.0}, unchanged=("track",)),
]

# The car body on a curve: its centre in the transition with the leading bogie and the
# trailing one still on the straight, then with the leading bogie past the transition's
# end (where each bogie's track system rolls at another rate than the centre's).
CAR_BODY_CURVE = {"V": 30.0, "curve_radius": 600.0, "cant": 0.05, "straight": 10.0, "transition": 40.0}

CAR_BODY_POINTS = [
    Point("defaults", unchanged=NO_CURVE),
    Point("in the transition", real={**CAR_BODY_CURVE, "track_start": 15.0}, unchanged=("track",)),
    Point("past its end", real={**CAR_BODY_CURVE, "track_start": 45.0, "psi_start": 1e-4},
          unchanged=("track",)),
    Point("generic", unchanged=NO_CURVE, start_time=1.0, real={
        "y_start": 1e-3, "z_start": -2e-3, "psi_start": 1e-4, "phi_start": 2e-4, "theta_start": -1e-4,
        **{f"{b}.{load}": value for b, value in (("leading", 1e3), ("trailing", -2e3))
           for load in ("F_y", "F_z", "M_z", "M_x")},
    }),
]


def other_table(folder):
    """The project's table with every column but y 0.1 % larger: geometry, contact
    ellipses and forces all change, the rows stay where they are."""
    rows = []
    for line in PROJECT_TABLE.read_text().splitlines():
        if line.startswith(("#", '"')):
            rows.append(line)
            continue
        y, *columns = line.split()
        rows.append(" ".join([y] + [repr(float(c) * 1.001) for c in columns]))
    path = pathlib.Path(folder) / "other-rsgeo.dat"
    path.write_text("\n".join(rows) + "\n")
    return path


def value_at(variable, point):
    """The variable's value at `point`: the point's, else its start."""
    if variable.name in point.real:
        return point.real[variable.name]
    if variable.name in point.string:
        return point.string[variable.name]
    if variable.type == "Real":
        return float(variable.start)
    if variable.type == "Integer":
        return int(variable.start)
    if variable.type == "Boolean":
        return variable.start in ("true", "1", True)
    return variable.start or ""


def track_file(folder):
    """A track file: a curve, which holds before its start too, so that it is under every
    body at the start."""
    path = pathlib.Path(folder) / "track.json"
    path.write_text('{"sections": [{"curve": {"length": 100, "radius": 800}}]}')
    return path


def dampers_file(folder):
    """A dampers file: the lateral dampers blowing off at 5 cm/s."""
    path = pathlib.Path(folder) / "dampers.json"
    path.write_text('{"D2": {"blow_off": {"damping": 29.2e3, "velocity": 0.05, "after": 5e3}}}')
    return path


def another_value(variable, point, folder):
    """A value of `variable` other than its value at `point`, valid for the model."""
    value = value_at(variable, point)
    if variable.name == "curve_radius" and value == 0.0:
        return 600.0
    if variable.type == "Real":
        return value + max(abs(value), 1.0) * 1e-3
    if variable.type == "Integer":
        return value + 1
    if variable.type == "Boolean":
        return not value
    return {  # the bogie's five strings
        "contact_table": str(other_table(folder)),
        "track": str(track_file(folder)),
        "dampers": str(dampers_file(folder)),
        "initial_state": "quasi-static",
        "integration_method": "tsit5",
    }[variable.name]


def setter(slave, variable):
    f, vr = slave.fmu, [variable.valueReference]
    return {
        "Real": lambda v: f.setReal(vr, [v]),
        "Integer": lambda v: f.setInteger(vr, [v]),
        "Boolean": lambda v: f.setBoolean(vr, [v]),
        "String": lambda v: f.setString(vr, [v]),
    }[variable.type]


def outputs_of(md):
    return [v for v in md.modelVariables if v.causality == "output"]


def moved_by(slave, point, knowns, folder):
    """{output name: names of the knowns whose change moved it}."""
    f = slave.fmu
    outputs = outputs_of(slave.md)
    reals = [v for v in outputs if v.type == "Real"]
    integers = [v for v in outputs if v.type == "Integer"]
    names = [v.name for v in reals + integers]

    def read():
        return [repr(x) for x in list(f.getReal([v.valueReference for v in reals]))
                + list(f.getInteger([v.valueReference for v in integers]))]

    before = read()
    found = {name: set() for name in names}
    for known in knowns:
        set_value = setter(slave, known)
        set_value(another_value(known, point, folder))
        for name, a, b in zip(names, before, read()):
            if a != b:
                found[name].add(known.name)
        set_value(value_at(known, point))
        assert read() == before, f"{point.name}: setting {known.name} back did not restore the outputs"
    return found


def started(model, point, initialize):
    slave = Slave(model)
    f = slave.fmu
    f.setupExperiment(startTime=point.start_time)
    slave.set(real=point.real, string=point.string)
    f.enterInitializationMode()
    if initialize:
        f.exitInitializationMode()
    return slave


def at_communication_point(model, folder, point, steps=20, step=1e-3):
    """What moves each output at a communication point of a run from `point`."""
    slave = started(model, point, initialize=True)
    try:
        for k in range(steps):
            slave.fmu.doStep(point.start_time + k * step, step)
        inputs = [v for v in model[0].modelVariables if v.causality == "input"]
        return moved_by(slave, point, inputs, folder)
    finally:
        slave.close()


def at_initialization(model, folder, point):
    """What moves each output in initialization mode at `point`."""
    slave = started(model, point, initialize=False)
    try:
        knowns = [v for v in model[0].modelVariables if v.causality in ("input", "parameter")
                  and v.name not in point.string and v.name not in point.unchanged]
        return moved_by(slave, point, knowns, folder)
    finally:
        slave.close()


def union(measures):
    out = {}
    for measure in measures:
        for name, knowns in measure.items():
            out.setdefault(name, set()).update(knowns)
    return out


def declared(md, which):
    """{output name: set of names it is declared to depend on, or None (all knowns)}."""
    return {u.variable.name: None if u.dependencies is None else {d.name for d in u.dependencies}
            for u in getattr(md, which)}
