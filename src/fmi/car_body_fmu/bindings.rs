//! What each variable of `fmus/CarBody/modelDescription.xml` means to the car body, and
//! the settings its parameters and inputs write to.

use crate::bogie::car_body_port::{CarBodyLoads, CarBodyMotion};
use crate::bogie::speed::SpeedProfile;
use crate::fmi::description::{Causality, Kind, Variability, Variable};
use crate::fmi::model::{FmuSettings, Value};
use crate::simulation::track_setup::{TrackOptions, FMU_PARAMETERS};
use crate::vehicle::car_body::{
    BogiePosition, CarBodyParameters, CAR_BODY_STATES, CAR_BODY_STATE_NAMES,
};
use crate::vehicle::track_following::CarBodyOnTrack;

/// The displacements that start values can give: y, z, ψ, φ, θ of the centre of mass.
pub const START_NAMES: [&str; 5] = [
    "y_start",
    "z_start",
    "psi_start",
    "phi_start",
    "theta_start",
];

/// The prefix of the centre of mass's outputs.
pub const CENTRE: &str = "centre_of_mass";

/// The track's values at the centre of mass: `centre_of_mass.<name>`.
pub const TRACK_OUTPUT_NAMES: [&str; 3] = ["s", "kappa", "cant"];

/// Real outputs: the motion at each bogie's point, the centre of mass's states, then the
/// track's values there.
pub const MOTIONS: usize = CarBodyMotion::NAMES.len();
pub const OUTPUT_COUNT: usize = 2 * MOTIONS + CAR_BODY_STATES + TRACK_OUTPUT_NAMES.len();
pub const LOADS: usize = CarBodyLoads::NAMES.len();
/// The input-derivative slot of the speed, after the loads'.
pub const SPEED_SLOT: usize = 2 * LOADS;

/// The car body's settings on a track, in the order of [`TRACK_SETTING_NAMES`].
pub const TRACK_SETTING_NAMES: [&str; 9] = [
    "curve_radius",
    "cant",
    "transition",
    "straight",
    "track_start",
    "ramp_acceleration",
    "ramp_start_time",
    "g",
    "h_P",
];

/// What a variable of `fmus/CarBody/modelDescription.xml` means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CarBodyBinding {
    /// Index into [`CarBodyParameters::NAMES`].
    Parameter(usize),
    /// Index into [`START_NAMES`].
    Start(usize),
    /// The input `<position>.<load>`: index into [`CarBodyLoads::NAMES`].
    Load(BogiePosition, usize),
    /// The output `<position>.<motion>`: index into [`CarBodyMotion::NAMES`].
    Motion(BogiePosition, usize),
    /// The output `centre_of_mass.<state>`: index into [`CAR_BODY_STATE_NAMES`].
    State(usize),
    /// The speed input V.
    Speed,
    /// A setting of the track: index into [`TRACK_SETTING_NAMES`].
    Track(usize),
    /// The parameter `track`: a track file.
    TrackFile,
    /// The output `centre_of_mass.<name>`: index into [`TRACK_OUTPUT_NAMES`].
    TrackOutput(usize),
}

impl CarBodyBinding {
    pub fn resolve(name: &str) -> Option<Self> {
        if let Some(i) = CarBodyParameters::NAMES.iter().position(|n| *n == name) {
            return Some(Self::Parameter(i));
        }
        if let Some(k) = START_NAMES.iter().position(|n| *n == name) {
            return Some(Self::Start(k));
        }
        if let Some(k) = TRACK_SETTING_NAMES.iter().position(|n| *n == name) {
            return Some(Self::Track(k));
        }
        match name {
            "V" => return Some(Self::Speed),
            "track" => return Some(Self::TrackFile),
            _ => {}
        }
        let (prefix, rest) = name.split_once('.')?;
        if prefix == CENTRE {
            if let Some(k) = TRACK_OUTPUT_NAMES.iter().position(|n| *n == rest) {
                return Some(Self::TrackOutput(k));
            }
            return CAR_BODY_STATE_NAMES
                .iter()
                .position(|n| *n == rest)
                .map(Self::State);
        }
        let bogie = BogiePosition::from_name(prefix)?;
        if let Some(k) = CarBodyLoads::NAMES.iter().position(|n| *n == rest) {
            return Some(Self::Load(bogie, k));
        }
        CarBodyMotion::NAMES
            .iter()
            .position(|n| *n == rest)
            .map(|k| Self::Motion(bogie, k))
    }

    /// The type and causality the variable must be declared with.
    pub fn declaration(self) -> (Kind, Causality) {
        match self {
            Self::Parameter(_) | Self::Start(_) | Self::Track(_) => {
                (Kind::Real, Causality::Parameter)
            }
            Self::TrackFile => (Kind::String, Causality::Parameter),
            Self::Load(..) | Self::Speed => (Kind::Real, Causality::Input),
            Self::Motion(..) | Self::State(_) | Self::TrackOutput(_) => {
                (Kind::Real, Causality::Output)
            }
        }
    }
}

/// Everything the car body's parameters and inputs set.
#[derive(Debug, Clone, PartialEq)]
pub struct CarBodySettings {
    pub params: CarBodyParameters,
    /// y, z, ψ, φ, θ of the centre of mass at the start time; the rates start at 0.
    pub start: [f64; 5],
    /// The loads of the two bogies, by [`BogiePosition::index`].
    pub loads: [CarBodyLoads; 2],
    /// The speed input V \[m/s\]: on a track, the bogies' speed.
    pub speed: f64,
    /// The values of [`TRACK_SETTING_NAMES`].
    pub track: [f64; 9],
    /// The parameter `track`: a track file; empty, none.
    pub track_file: String,
}

impl CarBodySettings {
    /// The speed profile for a step from `origin` with the input derivative `rate`
    /// ([`SpeedProfile::of_input`]), as the bogie's.
    pub fn speed_profile(&self, rate: f64, origin: f64) -> SpeedProfile {
        SpeedProfile::of_input(self.speed, rate, origin, self.track[5], self.track[6])
    }

    /// The car body's track from `start_time` on, as the bogie FMU's parameters of the
    /// same names give it, the centre at `track_start`; `None` on the spec's straight.
    /// A track file's irregularities are the bogies' (the rails under their
    /// wheelsets): the car body takes its alignment only. The transitions are bounded
    /// by each bogie FMU's wheelbase there, not here.
    pub fn on_track(&self, start_time: f64) -> Result<Option<CarBodyOnTrack>, String> {
        let [radius, cant, transition, straight, start, _, _, g, height] = self.track;
        let options = TrackOptions::of_fmu(
            &self.track_file,
            [radius, cant, transition, straight, start],
        );
        let Some(track) = options.following_with_wheelbase(&FMU_PARAMETERS, 0.0, start_time)?
        else {
            return Ok(None);
        };
        Ok(Some(CarBodyOnTrack {
            track: crate::bogie::track_following::TrackFollowing {
                rails: None,
                car_body_share: false,
                ..track
            },
            speed: self.speed_profile(0.0, start_time),
            height,
            g,
        }))
    }
}

pub fn load_slot(position: BogiePosition, k: usize) -> usize {
    position.index() * LOADS + k
}

pub fn load_mut(loads: &mut [CarBodyLoads; 2], position: BogiePosition, k: usize) -> &mut f64 {
    let load = &mut loads[position.index()];
    match k {
        0 => &mut load.lateral,
        1 => &mut load.vertical,
        2 => &mut load.yaw,
        _ => &mut load.roll,
    }
}

impl FmuSettings for CarBodySettings {
    type Binding = CarBodyBinding;

    fn bind(variable: &Variable) -> Result<CarBodyBinding, String> {
        let name = variable.name;
        let binding = CarBodyBinding::resolve(name).ok_or_else(|| {
            format!(
                "variable '{name}' of the car body's model description is not wired to the model"
            )
        })?;
        let (kind, causality) = binding.declaration();
        if (variable.kind, variable.causality) != (kind, causality) {
            return Err(format!(
                "variable '{name}' is declared {:?} {:?}; the car body serves it as {kind:?} {causality:?}",
                variable.kind, variable.causality
            ));
        }
        if variable.variability == Variability::Tunable {
            return Err(format!(
                "variable '{name}' is declared tunable; the car body's parameters are fixed"
            ));
        }
        Ok(binding)
    }

    fn blank() -> Self {
        CarBodySettings {
            params: CarBodyParameters::default(),
            start: [0.0; 5],
            loads: [CarBodyLoads::default(); 2],
            speed: 0.0,
            track: [0.0; 9],
            track_file: String::new(),
        }
    }

    fn real_problem(binding: CarBodyBinding, value: f64) -> Option<String> {
        match binding {
            CarBodyBinding::Parameter(i) => CarBodyParameters::default()
                .assign(CarBodyParameters::NAMES[i], value)
                .err()
                .map(|e| e.reason.to_string()),
            // As the bogie FMU's V.
            CarBodyBinding::Speed if value <= 0.0 => Some("must be > 0 m/s".into()),
            CarBodyBinding::Track(7) if value <= 0.0 => Some("must be > 0 m/s²".into()),
            _ => None,
        }
    }

    /// The track file is read, and checked, when the run is built.
    fn value_problem(_: CarBodyBinding, _: &Value) -> Option<String> {
        None
    }

    fn write(&mut self, binding: CarBodyBinding, value: &Value) -> Result<(), String> {
        if let (CarBodyBinding::TrackFile, Value::String(t)) = (binding, value) {
            self.track_file = t.to_string();
            return Ok(());
        }
        let Value::Real(x) = *value else {
            return Err(format!("{value:?} cannot be written to {binding:?}"));
        };
        match binding {
            CarBodyBinding::Speed => self.speed = x,
            CarBodyBinding::Track(k) => self.track[k] = x,
            CarBodyBinding::TrackFile => {
                return Err(format!(
                    "{value:?} cannot be written to the track file's path"
                ))
            }
            CarBodyBinding::Parameter(i) => self
                .params
                .assign(CarBodyParameters::NAMES[i], x)
                .map_err(|e| e.to_string())?,
            CarBodyBinding::Start(k) => self.start[k] = x,
            CarBodyBinding::Load(position, k) => *load_mut(&mut self.loads, position, k) = x,
            CarBodyBinding::Motion(..)
            | CarBodyBinding::State(_)
            | CarBodyBinding::TrackOutput(_) => return Err(format!("{binding:?} is an output")),
        }
        Ok(())
    }

    fn read(&self, binding: CarBodyBinding) -> Option<Value<'_>> {
        Some(Value::Real(match binding {
            CarBodyBinding::Parameter(i) => self.params.values()[i],
            CarBodyBinding::Start(k) => self.start[k],
            CarBodyBinding::Load(position, k) => self.loads[position.index()].values()[k],
            CarBodyBinding::Speed => self.speed,
            CarBodyBinding::Track(k) => self.track[k],
            CarBodyBinding::TrackFile => return Some(Value::String(&self.track_file)),
            CarBodyBinding::Motion(..)
            | CarBodyBinding::State(_)
            | CarBodyBinding::TrackOutput(_) => return None,
        }))
    }

    fn real_output(binding: CarBodyBinding) -> Option<usize> {
        match binding {
            CarBodyBinding::Motion(position, k) => Some(position.index() * MOTIONS + k),
            CarBodyBinding::State(k) => Some(2 * MOTIONS + k),
            CarBodyBinding::TrackOutput(k) => Some(2 * MOTIONS + CAR_BODY_STATES + k),
            _ => None,
        }
    }

    fn input_slot(binding: CarBodyBinding) -> Option<usize> {
        match binding {
            CarBodyBinding::Load(position, k) => Some(load_slot(position, k)),
            CarBodyBinding::Speed => Some(SPEED_SLOT),
            _ => None,
        }
    }

    /// The initial state is the start values on the track at the speed: the loads,
    /// read at each step, do not change it.
    fn rebuilds(binding: CarBodyBinding) -> bool {
        !matches!(binding, CarBodyBinding::Load(..))
    }

    fn set_tolerance(&mut self, tolerance: f64) -> Option<String> {
        Some(format!(
            "tolerance {tolerance} not used: the car body integrates each communication step in closed form, exactly"
        ))
    }
}
