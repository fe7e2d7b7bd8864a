//! The car-body FMU, `CarBody.fmu` (issue 9 part 2): the rigid car body of
//! `crate::vehicle::car_body`, moved by the loads of two bogies, the leading one at x = +l
//! and the trailing one at x = −l. Its inputs are what each bogie FMU outputs
//! (`car_body.F_y` … of the bogie → `leading.F_y` … here), its outputs what each bogie
//! takes (`leading.y` … here → `car_body.y` … of the bogie).
//!
//! Given the loads, the car body's equations are five double integrators: each
//! communication step is integrated in closed form, exactly, with the loads held or, with
//! input derivatives, linear over the step (docs/vehicle.md, eq. (V27)). There is no
//! internal integrator, hence no tolerance and no step counters.
//!
//! In the three parts of [`super::model`]: `bindings` what each variable of its
//! `modelDescription.xml` means and what it sets ([`CarBodySettings`]), this module the
//! run ([`CarBodyRun`], the [`FmuModel`]), `state` how both are saved in an FMU state
//! ([`state::CarBodyState`]).

pub mod bindings;
pub mod state;

use crate::bogie::car_body_port::CarBodyLoads;
use crate::vehicle::car_body::{
    advance, motion_at, motion_overflow, overflow, BogiePosition, CarBodyParameters,
    CAR_BODY_STATES,
};
use crate::vehicle::track_following::CarBodyOnTrack;

use super::description::{ModelDescription, CAR_BODY};
use super::model::{FmuModel, Services, StepOutcome};
use bindings::{
    load_slot, CarBodyBinding, CarBodySettings, LOADS, MOTIONS, OUTPUT_COUNT, SPEED_SLOT,
};

/// The car body as an FMU.
pub struct CarBodyFmu;

/// The running car body.
#[derive(Debug, Clone, PartialEq)]
pub struct CarBodyRun {
    pub params: CarBodyParameters,
    pub time: f64,
    /// The states of [`crate::vehicle::car_body::CAR_BODY_STATE_NAMES`].
    pub x: [f64; CAR_BODY_STATES],
    /// The track; `None`: the spec's straight.
    pub on_track: Option<CarBodyOnTrack>,
}

impl CarBodyRun {
    pub(super) fn check(&self) -> Result<(), String> {
        self.params.validate().map_err(|e| e.to_string())?;
        if !self.time.is_finite() || !self.x.iter().all(|v| v.is_finite()) {
            return Err("the stored car-body state is not finite".into());
        }
        if let Some(on_track) = &self.on_track {
            let t = &on_track.track;
            let finite = [
                t.origin_distance,
                t.origin_time,
                on_track.height,
                on_track.g,
            ]
            .iter()
            .all(|v| v.is_finite());
            if !finite || on_track.g <= 0.0 {
                return Err("the stored car-body track is not finite".into());
            }
            on_track.terms(self.time, &self.params)?;
        }
        Ok(())
    }

    /// The car body's motion at each bogie: on a track in that bogie's track system.
    fn motions(&self) -> Result<[crate::bogie::car_body_port::CarBodyMotion; 2], String> {
        match &self.on_track {
            Some(on_track) => on_track.motion_at_bogies(&self.params, &self.x, self.time),
            None => Ok(BogiePosition::BOTH.map(|p| motion_at(&self.params, &self.x, p))),
        }
    }
}

impl FmuModel for CarBodyFmu {
    const DESCRIPTION: &'static ModelDescription = &CAR_BODY;

    type Settings = CarBodySettings;
    type Run = CarBodyRun;
    type Rates = [f64; 2 * LOADS + 1];
    type Outputs = [f64; OUTPUT_COUNT];
    type Cache = ();
    type State = state::CarBodyState;

    fn integer_output(_: Option<&CarBodyRun>, _: CarBodyBinding) -> Option<u64> {
        None
    }

    fn build(
        _: Services<()>,
        settings: &CarBodySettings,
        start_time: f64,
    ) -> Result<CarBodyRun, String> {
        settings.params.validate().map_err(|e| e.to_string())?;
        let mut x = [0.0; CAR_BODY_STATES];
        for (k, value) in settings.start.iter().enumerate() {
            x[2 * k] = *value;
        }
        // Finite start values whose motion at a bogie is not (e.g. psi_start = 1e308 rad
        // at l = 7.5 m) would hand the bogies an infinite input.
        if let Some(why) = motion_overflow(&settings.params, &x) {
            return Err(format!("the start values are out of range: {why}"));
        }
        let run = CarBodyRun {
            params: settings.params,
            time: start_time,
            x,
            on_track: settings.on_track(start_time)?,
        };
        // The track's terms at the start (the speed there > 0).
        run.motions()?;
        Ok(run)
    }

    fn start_warnings(_: &CarBodyRun, _: &CarBodySettings) -> Vec<String> {
        Vec::new()
    }

    fn tune(_: &mut CarBodyRun, _: &CarBodySettings) -> Result<(), String> {
        Err("the car body's parameters are fixed during a run".into())
    }

    fn time(run: &CarBodyRun) -> f64 {
        run.time
    }

    fn outputs(run: &CarBodyRun, _costly: bool) -> Result<[f64; OUTPUT_COUNT], String> {
        let mut out = [0.0; OUTPUT_COUNT];
        let motions = run.motions()?;
        for position in BogiePosition::BOTH {
            let at = position.index() * MOTIONS;
            out[at..at + MOTIONS].copy_from_slice(&motions[position.index()].0);
        }
        let states = 2 * MOTIONS;
        out[states..states + CAR_BODY_STATES].copy_from_slice(&run.x);
        if let Some(on_track) = &run.on_track {
            let point = on_track.terms(run.time, &run.params)?.point;
            let s = on_track.track.distance_at(&on_track.speed, run.time);
            out[states + CAR_BODY_STATES..].copy_from_slice(&[s, point.curvature, point.cant]);
        }
        Ok(out)
    }

    fn step(
        run: &mut CarBodyRun,
        settings: &CarBodySettings,
        rates: &[f64; 2 * LOADS + 1],
        now: f64,
        target: f64,
    ) -> StepOutcome {
        let load_rates = BogiePosition::BOTH.map(|position| {
            let at = load_slot(position, 0);
            let mut values = [0.0; LOADS];
            values.copy_from_slice(&rates[at..at + LOADS]);
            CarBodyLoads::from_values(values)
        });
        let mut x = run.x;
        // A discarded step leaves the run as it was, its track's origin too.
        let mut on_track = run.on_track.clone();
        match &mut on_track {
            Some(on_track) => {
                on_track.set_speed(settings.speed_profile(rates[SPEED_SLOT], now), now);
                let advanced = on_track.advance(
                    &run.params,
                    &mut x,
                    &settings.loads,
                    &load_rates,
                    now,
                    target,
                );
                if let Err(why) = advanced {
                    return StepOutcome::Discard {
                        why,
                        ends_the_run: false,
                    };
                }
            }
            None => advance(
                &run.params,
                &mut x,
                &settings.loads,
                &load_rates,
                target - now,
            ),
        }
        if let Some(why) =
            overflow(&x, &settings.loads).or_else(|| motion_overflow(&run.params, &x))
        {
            return StepOutcome::Discard {
                why,
                ends_the_run: false,
            };
        }
        run.x = x;
        run.time = target;
        run.on_track = on_track;
        StepOutcome::Ok
    }
}

#[cfg(test)]
mod tests {
    use super::bindings::*;
    use super::*;
    use crate::bogie::car_body_port::CarBodyMotion;
    use crate::fmi::description::{Causality, Kind, Variability, Variable};
    use crate::fmi::instance::{Instance, Slave, Status};
    use crate::fmi::model::start_settings;
    use crate::fmi::model::FmuSettings;

    fn vr(name: &str) -> u32 {
        CAR_BODY
            .by_name(name)
            .map(|v| v.value_reference)
            .unwrap_or(u32::MAX)
    }

    fn started() -> Instance<CarBodyFmu> {
        let mut instance = Instance::<CarBodyFmu>::new(CAR_BODY.guid, None, false).unwrap();
        assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(instance.enter_initialization_mode(), Status::Ok);
        assert_eq!(instance.exit_initialization_mode(), Status::Ok);
        instance
    }

    #[test]
    fn every_variable_is_wired_and_every_quantity_declared() {
        let bindings: Vec<CarBodyBinding> = CAR_BODY
            .model_variables()
            .map(|v| CarBodySettings::bind(v).unwrap_or_else(|e| panic!("{e}")))
            .collect();
        for i in 0..CarBodyParameters::NAMES.len() {
            assert!(bindings.contains(&CarBodyBinding::Parameter(i)));
        }
        for k in 0..START_NAMES.len() {
            assert!(bindings.contains(&CarBodyBinding::Start(k)));
        }
        for position in BogiePosition::BOTH {
            for k in 0..LOADS {
                assert!(bindings.contains(&CarBodyBinding::Load(position, k)));
            }
            for k in 0..MOTIONS {
                assert!(bindings.contains(&CarBodyBinding::Motion(position, k)));
            }
        }
        for k in 0..CAR_BODY_STATES {
            assert!(bindings.contains(&CarBodyBinding::State(k)));
        }
        for k in 0..TRACK_SETTING_NAMES.len() {
            assert!(bindings.contains(&CarBodyBinding::Track(k)));
        }
        for k in 0..TRACK_OUTPUT_NAMES.len() {
            assert!(bindings.contains(&CarBodyBinding::TrackOutput(k)));
        }
        assert!(bindings.contains(&CarBodyBinding::Speed));
        assert!(bindings.contains(&CarBodyBinding::TrackFile));
        let track = 1 + TRACK_SETTING_NAMES.len() + 1;
        assert_eq!(bindings.len(), 6 + 5 + 2 * LOADS + OUTPUT_COUNT + track);
    }

    #[test]
    fn start_values_are_the_issues_defaults() {
        let s = start_settings::<CarBodyFmu>().unwrap();
        assert_eq!(s.params, CarBodyParameters::default());
        assert_eq!(s.start, [0.0; 5]);
        assert_eq!(s.loads, [CarBodyLoads::default(); 2]);
        // On a track: the bogie FMU's defaults (V, g) and the spec's r0 + h1 + h2.
        let bogie = crate::bogie::params::Parameters::default();
        assert_eq!(s.speed, 135.0);
        assert_eq!(s.track[7], bogie.g);
        assert_eq!(
            s.track[8],
            crate::vehicle::track_following::suspension_height(&bogie)
        );
        assert_eq!(s.on_track(0.0), Ok(None));
    }

    /// Each bogie's port carries the port's units, as the bogie FMU's port does.
    #[test]
    fn the_ports_units_agree_with_the_model_description() {
        let ports = CarBodyMotion::NAMES
            .iter()
            .zip(CarBodyMotion::UNITS)
            .chain(CarBodyLoads::NAMES.iter().zip(CarBodyLoads::UNITS));
        for (name, unit) in ports {
            for position in ["leading", "trailing"] {
                let name = format!("{position}.{name}");
                let v = CAR_BODY.by_name(&name).unwrap_or_else(|| panic!("{name}"));
                assert_eq!(v.unit, Some(unit), "unit of {name}");
            }
        }
    }

    #[test]
    fn a_declaration_the_model_cannot_serve_is_refused() {
        let input_as_output = Variable {
            name: "leading.F_y",
            value_reference: 0,
            kind: Kind::Real,
            causality: Causality::Output,
            variability: Variability::Continuous,
            start: crate::fmi::description::Start::None,
            unit: Some("N"),
            description: "",
        };
        let err = CarBodySettings::bind(&input_as_output).unwrap_err();
        assert!(err.contains("serves it as Real Input"), "{err}");
        let unknown = Variable {
            name: "middle.F_y",
            ..input_as_output
        };
        assert!(CarBodySettings::bind(&unknown)
            .unwrap_err()
            .contains("not wired"));
    }

    /// A lateral force at the leading bogie alone: the centre of mass accelerates by
    /// F/m, the body yaws by F l / I_z and rolls by F h_c / I_x (V17, V19, V20), and
    /// after one step every state is the closed form's.
    #[test]
    fn a_step_moves_the_body_as_the_equations_say() {
        let mut instance = started();
        let (force, h) = (1.0e4, 0.5);
        assert_eq!(
            instance.set_real(&[vr("leading.F_y")], &[force]),
            Status::Ok
        );
        assert_eq!(instance.do_step(0.0, h), Status::Ok);
        let p = CarBodyParameters::default();
        let names = [
            "centre_of_mass.y",
            "centre_of_mass.psi",
            "centre_of_mass.phi",
            "centre_of_mass.y_dot",
        ];
        let mut got = [0.0; 4];
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        assert_eq!(instance.get_real(&vrs, &mut got), Status::Ok);
        let expected = [
            force / p.mass * h * h / 2.0,
            force * p.l / p.i_z * h * h / 2.0,
            force * p.h_c / p.i_x * h * h / 2.0,
            force / p.mass * h,
        ];
        for ((name, g), e) in names.iter().zip(got).zip(expected) {
            assert!((g - e).abs() <= 1e-15 * e.abs(), "{name}: {g} against {e}");
        }
        // The leading point moves by y + l ψ + h_c φ, the trailing one by y − l ψ + h_c φ.
        let mut points = [0.0; 2];
        assert_eq!(
            instance.get_real(&[vr("leading.y"), vr("trailing.y")], &mut points),
            Status::Ok
        );
        let [y, psi, phi, _] = expected;
        assert!((points[0] - (y + p.l * psi + p.h_c * phi)).abs() < 1e-15);
        assert!((points[1] - (y - p.l * psi + p.h_c * phi)).abs() < 1e-15);
    }

    /// A load's derivative acts within the step: a ramp of the vertical force from 0
    /// gives z = Ḟ h³ / (6 m), and the same bytes of state replay it.
    #[test]
    fn input_derivatives_act_within_the_step_and_states_replay() {
        let mut instance = started();
        let rate = 2.0e5;
        assert_eq!(
            instance.set_real_input_derivatives(&[vr("trailing.F_z")], &[1], &[rate]),
            Status::Ok
        );
        let saved = instance.get_state();
        let bytes = instance.serialize(&saved).unwrap();
        let h = 0.2;
        assert_eq!(instance.do_step(0.0, h), Status::Ok);
        let mut z = [0.0];
        assert_eq!(
            instance.get_real(&[vr("centre_of_mass.z")], &mut z),
            Status::Ok
        );
        let p = CarBodyParameters::default();
        let expected = rate * h.powi(3) / (6.0 * p.mass);
        assert!(
            (z[0] - expected).abs() <= 1e-14 * expected,
            "{} against {expected}",
            z[0]
        );
        let first_run = z[0];
        // The derivative applied to that step only.
        assert_eq!(instance.do_step(h, h), Status::Ok);
        let mut z_dot = [0.0];
        assert_eq!(
            instance.get_real(&[vr("centre_of_mass.z_dot")], &mut z_dot),
            Status::Ok
        );
        let expected_rate = rate * h * h / (2.0 * p.mass);
        assert!((z_dot[0] - expected_rate).abs() <= 1e-14 * expected_rate);
        // Back to the saved state through the bytes: the same step again, and the
        // restored state serializes to the same bytes.
        let restored = instance.deserialize(&bytes).unwrap();
        assert_eq!(instance.serialize(&restored).unwrap(), bytes);
        assert_eq!(instance.set_state(&restored), Status::Ok);
        assert_eq!(instance.do_step(0.0, h), Status::Ok);
        assert_eq!(
            instance.get_real(&[vr("centre_of_mass.z")], &mut z),
            Status::Ok
        );
        assert_eq!(z[0].to_bits(), first_run.to_bits());
    }

    /// An instance put on the 600 m curve of the co-simulation tests (20 m straight,
    /// 40 m transition, 0.1 rad of cant) at 40 m/s, its centre at `start`, initialised.
    fn on_a_curve(start: f64) -> Instance<CarBodyFmu> {
        let mut instance = Instance::<CarBodyFmu>::new(CAR_BODY.guid, None, false).unwrap();
        let names = [
            "V",
            "curve_radius",
            "cant",
            "straight",
            "transition",
            "track_start",
        ];
        let values = [40.0, 600.0, 0.1, 20.0, 40.0, start];
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        assert_eq!(instance.set_real(&vrs, &values), Status::Ok);
        assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(instance.enter_initialization_mode(), Status::Ok);
        assert_eq!(instance.exit_initialization_mode(), Status::Ok);
        instance
    }

    /// Without loads, in the curve, the car body falls outward at the unbalanced
    /// acceleration V² κ − g φ_t and its track outputs are the curve's; a state saved on
    /// the track replays the step to the bit.
    #[test]
    fn on_a_curve_the_body_falls_outward_and_its_states_replay() {
        let mut instance = on_a_curve(100.0);
        let saved = instance.get_state();
        let bytes = instance.serialize(&saved).unwrap();
        let h = 0.1;
        assert_eq!(instance.do_step(0.0, h), Status::Ok);
        let names = [
            "centre_of_mass.y",
            "centre_of_mass.s",
            "centre_of_mass.kappa",
            "centre_of_mass.cant",
        ];
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut got = [0.0; 4];
        assert_eq!(instance.get_real(&vrs, &mut got), Status::Ok);
        let unbalanced = 40.0f64.powi(2) / 600.0 - 9.81 * 0.1;
        let expected = -unbalanced * h * h / 2.0;
        assert!(
            (got[0] - expected).abs() <= 1e-14 * expected.abs(),
            "{got:?}"
        );
        assert_eq!(got[1..], [104.0, 1.0 / 600.0, 0.1]);
        let restored = instance.deserialize(&bytes).unwrap();
        assert_eq!(instance.serialize(&restored).unwrap(), bytes);
        assert_eq!(instance.set_state(&restored), Status::Ok);
        assert_eq!(instance.do_step(0.0, h), Status::Ok);
        let mut again = [0.0; 4];
        assert_eq!(instance.get_real(&vrs, &mut again), Status::Ok);
        assert_eq!(again.map(f64::to_bits), got.map(f64::to_bits));
    }

    /// A bad track is refused at initialization, naming the parameter and its value; a
    /// speed of 0 when it is set.
    #[test]
    fn a_bad_track_is_refused_by_name() {
        for (name, value, expected) in [
            (
                "cant",
                0.3,
                "cant = 0.3: must be finite and within ±0.2 rad",
            ),
            ("curve_radius", 0.5, "curve_radius = 0.5"),
            (
                "track_start",
                5.0,
                "track_start = 5: there is no track to start on",
            ),
        ] {
            let mut instance = Instance::<CarBodyFmu>::new(CAR_BODY.guid, None, false).unwrap();
            if name == "cant" {
                assert_eq!(
                    instance.set_real(&[vr("curve_radius")], &[600.0]),
                    Status::Ok
                );
            }
            assert_eq!(instance.set_real(&[vr(name)], &[value]), Status::Ok);
            assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
            assert_eq!(instance.enter_initialization_mode(), Status::Ok);
            assert_eq!(instance.exit_initialization_mode(), Status::Error);
            let all = messages(&mut instance).join("\n");
            assert!(all.contains(expected), "{name}: {all}");
        }
        let mut instance = Instance::<CarBodyFmu>::new(CAR_BODY.guid, None, false).unwrap();
        assert_eq!(instance.set_real(&[vr("V")], &[0.0]), Status::Error);
        let all = messages(&mut instance).join("\n");
        assert!(all.contains("must be > 0 m/s"), "{all}");
    }

    fn messages(instance: &mut Instance<CarBodyFmu>) -> Vec<String> {
        instance
            .take_records()
            .into_iter()
            .map(|r| r.message)
            .collect()
    }

    /// Found by the random call sequences (tests/python/test_random_calls.py): a finite
    /// yaw of 1e308 rad was accepted, and the leading bogie's input y = y + l ψ + h_c φ
    /// read -inf with fmi2OK. Now the start is refused, and so is a step that takes a
    /// finite state to an infinite motion at a bogie.
    #[test]
    fn a_motion_at_the_bogies_out_of_range_is_refused() {
        let mut instance = Instance::<CarBodyFmu>::new(CAR_BODY.guid, None, false).unwrap();
        assert_eq!(instance.set_real(&[vr("psi_start")], &[1e308]), Status::Ok);
        assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(instance.enter_initialization_mode(), Status::Ok);
        assert_eq!(instance.exit_initialization_mode(), Status::Error);
        let refused = messages(&mut instance).join("\n");
        assert!(
            refused.contains("the start values are out of range")
                && refused.contains("leading bogie's reference point would be y = inf m")
                && refused.contains("psi = 1e308"),
            "{refused}"
        );
        let mut y = [0.0];
        assert_eq!(instance.get_real(&[vr("leading.y")], &mut y), Status::Error);

        // ψ from 2e307 to 3e307 in one step under a yaw moment, with I_z = 1 kg m²: the
        // state stays finite, l ψ = 2.25e308 does not.
        let mut instance = Instance::<CarBodyFmu>::new(CAR_BODY.guid, None, false).unwrap();
        let (psi, moment) = (2e307, 2e307);
        assert_eq!(
            instance.set_real(&[vr("psi_start"), vr("I_cz")], &[psi, 1.0]),
            Status::Ok
        );
        assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(instance.enter_initialization_mode(), Status::Ok);
        assert_eq!(instance.exit_initialization_mode(), Status::Ok);
        assert_eq!(
            instance.set_real(&[vr("leading.M_z")], &[moment]),
            Status::Ok
        );
        assert_eq!(instance.do_step(0.0, 1.0), Status::Discard);
        let discarded = messages(&mut instance).join("\n");
        assert!(
            discarded.contains("leading bogie's reference point would be y = inf m")
                && discarded.contains("psi = 3e307"),
            "{discarded}"
        );
        // The body keeps its last state, whose motion is finite.
        let mut kept = [0.0; 2];
        assert_eq!(
            instance.get_real(&[vr("centre_of_mass.psi"), vr("leading.y")], &mut kept),
            Status::Ok
        );
        assert_eq!(kept[0], psi);
        assert!(kept[1].is_finite());
    }

    #[test]
    fn bad_values_are_refused_by_name() {
        let mut instance = Instance::<CarBodyFmu>::new(CAR_BODY.guid, None, false).unwrap();
        assert_eq!(instance.set_real(&[vr("m_c")], &[-1.0]), Status::Error);
        assert_eq!(
            instance.set_real(&[vr("leading.M_x")], &[f64::NAN]),
            Status::Error
        );
        assert_eq!(instance.set_real(&[vr("leading.y")], &[0.0]), Status::Error);
        let messages = messages(&mut instance);
        assert!(
            messages[0].contains("m_c = -1") && messages[0].contains("> 0"),
            "{messages:?}"
        );
        assert!(
            messages[1].contains("leading.M_x = NaN is not finite"),
            "{messages:?}"
        );
        assert!(
            messages[2].contains("'leading.y' is an output"),
            "{messages:?}"
        );
        // Nothing was written.
        assert_eq!(
            instance.core().settings().params,
            CarBodyParameters::default()
        );
    }
}
