"""The start values that put `vehicle.ssp`'s wagon on a track (docs/track.md, "The
co-simulated wagon"): the same track for the three FMUs, the car body's centre at
`start`, the leading bogie's frame at start + l and the trailing one's at start - l, and
the bogies' `car_body_share` off, since the car-body FMU carries its own centrifugal
load. The FMUs refuse a bad track themselves, naming the parameter."""

CAR_BODY = "car_body"
BOGIES = {"leading": 1.0, "trailing": -1.0}


def track_start_values(curve_radius=0.0, cant=0.0, transition=0.0, straight=0.0, start=0.0, track=None,
                       speed=None, l=7.5, start_values=None):
    """`start_values` ({element: {variable: value}}) with the wagon put on a curve of
    `curve_radius` [m] with `cant` [rad] after `straight` and `transition` [m], or on the
    track file `track`; `speed` [m/s], if given, is each FMU's V; `l` [m] is the car
    body's half bogie distance (the car-body FMU's `l`)."""
    common = {"track": str(track)} if track is not None else {
        "curve_radius": curve_radius, "cant": cant, "transition": transition, "straight": straight}
    if speed is not None:
        common["V"] = speed
    values = {name: dict(v) for name, v in (start_values or {}).items()}
    values.setdefault(CAR_BODY, {}).update(common, track_start=start, l=l)
    for bogie, sign in BOGIES.items():
        values.setdefault(bogie, {}).update(common, track_start=start + sign * l, car_body_share=False)
    return values
