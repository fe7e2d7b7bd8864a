//! Nonlinear secondary dampers (`docs/vehicle.md`, "Nonlinear dampers"): curves that are
//! the spec's linear laws give the spec's motion, the linear analysis sees only a curve's
//! slope at rest, a blow-off weakens the hunting's damping, and the command line refuses
//! a damper given twice.

mod common;

use std::sync::Arc;

use cooperrider_bogie::bogie::dampers::{DamperCurve, SecondaryDampers};
use cooperrider_bogie::bogie::state::{position_index, Body, Coordinate, STATES};
use cooperrider_bogie::stability::analysis::{linear_analysis, StabilitySettings};
use cooperrider_bogie::{Parameters, Setup, SpeedProfile};

/// A straight line of slope `c` through the origin, as a table.
fn linear(c: f64) -> DamperCurve {
    DamperCurve::table(&[(0.0, 0.0), (1.0, c)]).unwrap()
}

/// The spec's three dampers as curves.
fn spec_as_curves() -> SecondaryDampers {
    let p = Parameters::default();
    SecondaryDampers {
        vertical: Some(linear(p.d_1)),
        lateral: Some(linear(p.d_2)),
        yaw: Some(linear(p.d_3)),
    }
}

/// The states of a 2 s run at `speed` on the project's table with `dampers`, every 10 ms.
fn run(speed: f64, dampers: Option<SecondaryDampers>) -> Vec<[f64; STATES]> {
    let setup = Setup {
        speed: SpeedProfile::constant(speed),
        dampers: dampers.map(Arc::new),
        ..Setup::default()
    };
    let mut simulation = setup.build(common::project_table()).unwrap();
    let mut states = Vec::new();
    simulation
        .run(2.0, 0.01, |_, x| {
            states.push(*x);
            Ok(())
        })
        .unwrap();
    states
}

/// The spec's dampers given as curves move the bogie as the spec's laws do: the decay at
/// 40 m/s over 2 s agrees to the integration's tolerance (1e-6). The vertical dampers'
/// forces are summed side by side, so their last bits may differ, and a last bit may
/// change the step controller's choices; the forces themselves agree to 1e-12
/// (`suspension::tests`).
#[test]
fn the_spec_laws_as_curves_give_the_spec_run() {
    let spec = run(40.0, None);
    let curves = run(40.0, Some(spec_as_curves()));
    let largest = spec
        .iter()
        .zip(&curves)
        .flat_map(|(a, b)| (0..24).step_by(2).map(move |i| (a[i] - b[i]).abs()))
        .fold(0.0, f64::max);
    assert!(largest < 5e-6, "{largest}");
    // The run moved: the comparison is of motion, not of rest.
    assert!(spec.iter().any(|x| x[0].abs() > 1e-4));
}

/// The linearisation about the centred running sees each curve's slope at rest only: a
/// blow-off above rest leaves v_H where the spec's laws put it; a yaw damper one and a
/// half times as steep at rest moves it.
#[test]
fn the_linear_analysis_sees_a_curves_slope_at_rest() {
    let table = common::project_table();
    let settings = StabilitySettings::default();
    let v_h = |dampers: Option<SecondaryDampers>| {
        let setup = Setup {
            dampers: dampers.map(Arc::new),
            ..Setup::default()
        };
        linear_analysis(&setup, &table, &settings).unwrap().0.speed
    };
    let p = Parameters::default();
    let spec = v_h(None);
    let blow_off = v_h(Some(SecondaryDampers {
        lateral: Some(DamperCurve::blow_off(p.d_2, 0.01, 2e3).unwrap()),
        yaw: Some(DamperCurve::blow_off(p.d_3, 0.005, 50e3).unwrap()),
        ..SecondaryDampers::default()
    }));
    assert!((blow_off - spec).abs() < 1e-6, "{blow_off} against {spec}");
    let steeper = v_h(Some(SecondaryDampers {
        yaw: Some(
            DamperCurve::table(&[(0.0, 0.0), (0.01, 1.5 * p.d_3 * 0.01), (0.1, 2e4)]).unwrap(),
        ),
        ..SecondaryDampers::default()
    }));
    assert!((steeper - spec).abs() > 0.5, "{steeper} against {spec}");
}

/// Above v_H the hunting grows until the flanges hold it; a yaw damper that blows off at
/// 5 mrad/s (to a tenth of its slope) lets it grow further: the frame's yaw swings wider.
#[test]
fn a_blow_off_lets_the_hunting_grow() {
    let p = Parameters::default();
    let frame_yaw = position_index(Body::Frame, Coordinate::Yaw);
    let yaw_amplitude = |states: &[[f64; STATES]]| {
        states[100..]
            .iter()
            .map(|x| x[frame_yaw].abs())
            .fold(0.0, f64::max)
    };
    let spec = yaw_amplitude(&run(100.0, None));
    let weak = yaw_amplitude(&run(
        100.0,
        Some(SecondaryDampers {
            yaw: Some(DamperCurve::blow_off(p.d_3, 0.005, 0.1 * p.d_3).unwrap()),
            ..SecondaryDampers::default()
        }),
    ));
    assert!(weak > 1.2 * spec, "{weak} against {spec} rad");
}

/// `--dampers` on the command line: a damper both given a curve and set is refused (2),
/// naming both; a file's fault names the file and the field.
#[test]
fn the_command_line_refuses_a_damper_given_twice() {
    let dir = common::scratch_dir("dampers");
    let file = dir.join("blow.json");
    std::fs::write(
        &file,
        r#"{"D2": {"blow_off": {"damping": 29.2e3, "velocity": 0.01, "after": 2e3}}}"#,
    )
    .unwrap();
    let out = dir.join("run.csv");
    let refused = |args: &[&std::ffi::OsStr]| {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_bogie"))
            .args(args)
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2));
        String::from_utf8_lossy(&output.stderr).to_string()
    };
    let stderr = refused(&[
        "simulate".as_ref(),
        "--dampers".as_ref(),
        file.as_os_str(),
        "--set".as_ref(),
        "D2=1000".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(
        stderr.contains("--set D2=1000: ") && stderr.contains("gives D2 a curve"),
        "{stderr}"
    );
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"D2": {"table": [[0, 0], [0.1, 10], [0.2, 5]]}}"#).unwrap();
    let stderr = refused(&[
        "vehicle".as_ref(),
        "simulate".as_ref(),
        "--dampers".as_ref(),
        bad.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(
        stderr.contains(&format!(
            "dampers {}: D2.table: point 2: force 5 falls below",
            bad.display()
        )),
        "{stderr}"
    );
    let (ok, _, stderr) = common::bogie(&[
        "vehicle".as_ref(),
        "simulate".as_ref(),
        "--t-end".as_ref(),
        "0.2".as_ref(),
        "--dampers".as_ref(),
        file.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(ok, "{stderr}");
}

/// The documented example is a valid file whose curves keep the spec's slopes at rest.
#[test]
fn the_example_dampers_file_is_valid() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/examples/dampers.json");
    let dampers = SecondaryDampers::from_file(&path).unwrap();
    let p = Parameters::default();
    assert_eq!(dampers.lateral.as_ref().unwrap().slope_at_rest(), p.d_2);
    assert_eq!(dampers.yaw.as_ref().unwrap().slope_at_rest(), p.d_3);
    assert!(dampers.vertical.is_none());
}
