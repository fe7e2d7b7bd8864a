//! The nonlinear dampers' reader (`SecondaryDampers::parse`): any text is a set of
//! curves or an error naming the damper and the field; an accepted curve is odd and
//! monotone, and finite at every finite velocity.
#![no_main]

use cooperrider_bogie::bogie::dampers::SecondaryDampers;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(dampers) = SecondaryDampers::parse(text) else {
        return;
    };
    for curve in [&dampers.vertical, &dampers.lateral, &dampers.yaw]
        .into_iter()
        .flatten()
    {
        let mut previous = f64::NEG_INFINITY;
        for k in -40..=40 {
            let v = f64::from(k) * 0.025;
            let f = curve.force(v);
            assert!(f.is_finite(), "{f} at {v} m/s");
            assert!(f >= previous, "not monotone at {v} m/s");
            assert_eq!(f, -curve.force(-v), "not odd at {v} m/s");
            previous = f;
        }
    }
});
