"""The model structure declares what the FMUs do: each output's `dependencies`, at a
communication point (`<Outputs>`) and in initialization mode (`<InitialUnknowns>`), are
the knowns that move it within zero time, measured by changing each one alone
(model_structure.py) at each FMU's defaults and at a generic point. Omitted dependencies
mean "all knowns" (FMI 2.0, section 2.2.8); the bogie's initial outputs keep that where
they depend on any known, since the static equilibrium couples every parameter."""

from fmpy.validation import validate_fmu

import model_structure as ms


def measured(model, points, tmp_path):
    return (ms.union(ms.at_communication_point(model, tmp_path, p) for p in points),
            ms.union(ms.at_initialization(model, tmp_path, p) for p in points))


def check(model, points, tmp_path, exact_initial):
    md = model[0]
    at_points, at_start = measured(model, points, tmp_path)
    outputs = ms.declared(md, "outputs")
    assert set(outputs) == set(at_points)
    for name, knowns in at_points.items():
        assert outputs[name] == knowns, f"{name}: declared {outputs[name]}, moved by {knowns}"
    initial = ms.declared(md, "initialUnknowns")
    assert set(initial) == set(at_start)
    for name, knowns in at_start.items():
        if exact_initial or not knowns:
            assert initial[name] == knowns, f"{name}: declared {initial[name]}, moved by {knowns}"
        else:
            assert initial[name] is None, f"{name}: declared {initial[name]}, moved by {knowns}"
    return at_points, at_start


def test_the_bogies_outputs_depend_on_no_input_and_its_start_as_declared(model, fmu_path, tmp_path):
    assert validate_fmu(str(fmu_path)) == []
    at_points, at_start = check(model, ms.BOGIE_POINTS, tmp_path, exact_initial=False)
    # What the measure can see: at initialization the loads on the car body follow its
    # motion, the creep forces the speed, the states their disturbances and the static
    # equilibrium (the heights) the table and the loads.
    assert {"car_body.y", "car_body.y_dot"} <= at_start["car_body.F_y"]
    assert {"car_body.psi", "car_body.psi_dot"} <= at_start["car_body.M_z"]
    assert "V" in at_start["front.left.F_y"] and "V" in at_start["V_actual"]
    assert at_start["front.y"] == {"front.y_start"}
    assert {"contact_table", "m_c", "k3"} <= at_start["front.z"]
    assert at_start["front.y_dot"] == set()
    assert all(not knowns for knowns in at_points.values())


def test_the_car_bodys_motion_depends_on_its_start_and_geometry_never_on_the_loads(
        car_body_model, car_body_path, tmp_path):
    assert validate_fmu(str(car_body_path)) == []
    _, at_start = check(car_body_model, ms.CAR_BODY_POINTS, tmp_path, exact_initial=True)
    track = {"track", "curve_radius", "cant", "transition", "straight", "track_start"}
    # The rigid body's kinematics, and on a track that bogie's track system there.
    assert at_start["leading.y"] == {"y_start", "psi_start", "phi_start", "l", "h_c", "h_P"} | track
    # The rates at the start: the track system's, at the speed V; the body is at rest.
    assert "V" in at_start["trailing.y_dot"] and "V" not in at_start["trailing.y"]
    assert at_start["trailing.z"] == {"z_start", "theta_start", "l"}
    # The loads, the bogies' outputs: no loop through them. (V is the master's, as the
    # bogies' V is.)
    loads = {v.name for v in car_body_model[0].modelVariables if v.causality == "input"} - {"V"}
    assert len(loads) == 8
    assert all(not (knowns & loads) for knowns in at_start.values())
