//! The bogie FMU, `CooperriderBogie.fmu`: the engine's [`Simulation`] and its on-line
//! running-safety figures ([`BogieRun`]) behind the FMI layer, in the three parts of [`super::model`]: `bindings` what each variable of its
//! `modelDescription.xml` means and what it sets ([`BogieSettings`], the
//! [`super::model::FmuSettings`]), this module the run (built, stepped, tuned, read: the
//! [`FmuModel`]), `state` how both are saved in an FMU state ([`state::BogieState`]).

pub mod bindings;
pub mod state;

use std::path::PathBuf;
use std::sync::Arc;

use crate::bogie::model::ModelError;
use crate::bogie::report::{Snapshot, CONTACT_QUANTITIES, QUANTITY_COUNT};
use crate::bogie::speed::LOWEST_VALID_SPEED;
use crate::integrator::IntegrationError;
use crate::running_safety::{OnlineFigures, ONLINE_NAMES, PEAK_NAMES};
use crate::simulation::{low_speed_warning, start_warnings, Simulation, SimulationError};
use crate::support::figure::Figure;
use crate::table::{rounded_metres, ContactTable};

use super::description::{ModelDescription, BOGIE};
use super::model::{FmuModel, Services, StepOutcome};
use bindings::{BogieBinding, BogieSettings, Statistic, CAR_BODY_SLOTS, SPEED_SLOT};

/// The bogie as an FMU.
pub struct BogieFmu;

/// The real outputs: the engine's reported quantities, then each body's s, κ and cant,
/// then the on-line running-safety figures.
pub const OUTPUTS: usize = QUANTITY_COUNT + TRACK_OUTPUTS + SAFETY_OUTPUTS;
pub const TRACK_OUTPUTS: usize = 3 * crate::bogie::track_following::TRACK_QUANTITIES.len();
const SAFETY_OUTPUTS: usize = ONLINE_NAMES.len() + PEAK_NAMES.len();

/// A running bogie FMU: the engine's run, and the running-safety figures it gives at
/// every communication point, sampled within its steps.
#[derive(Debug, Clone)]
pub struct BogieRun {
    pub simulation: Simulation,
    pub safety: OnlineFigures,
}

/// The contact table last loaded, by path; kept until fmi2Reset.
pub type TableCache = Option<(PathBuf, Arc<ContactTable>)>;

/// The contact table the settings name: the file given in `contact_table` (a relative
/// path from the working directory), or `resources/rsgeo.dat` when it is empty. Loaded
/// once per path until fmi2Reset.
pub(super) fn table(
    services: Services<TableCache>,
    settings: &BogieSettings,
) -> Result<Arc<ContactTable>, String> {
    let path = if settings.contact_table.is_empty() {
        let resources = services.resources.clone().map_err(|why| {
            format!("the FMU's own contact table is needed (contact_table is empty) but {why}")
        })?;
        resources.join("rsgeo.dat")
    } else {
        // A relative path is the master's working directory's, as the operating system
        // would take it; made absolute here so that the log and every message say which
        // file was meant, and so that a master changing its directory cannot be handed
        // the table cached under the same relative name.
        std::path::absolute(&settings.contact_table).map_err(|e| {
            format!(
                "contact_table {:?} is relative to the working directory, which cannot be read: {e}",
                settings.contact_table
            )
        })?
    };
    if let Some((cached, table)) = services.cache.as_ref() {
        if *cached == path {
            return Ok(table.clone());
        }
    }
    let table = Arc::new(ContactTable::from_file(&path).map_err(|e| e.to_string())?);
    for notice in table.notices() {
        services.log.event(notice.clone());
    }
    services.log.event(format!(
        "loaded contact table {} ({} rows, y from {} to {} m), SHA-256 {}",
        path.display(),
        table.len(),
        rounded_metres(table.y_min()),
        rounded_metres(table.y_max()),
        table.sha256()
    ));
    *services.cache = Some((path, table.clone()));
    Ok(table)
}

impl FmuModel for BogieFmu {
    const DESCRIPTION: &'static ModelDescription = &BOGIE;

    type Settings = BogieSettings;
    type Run = BogieRun;
    type Rates = [f64; 9];
    type Outputs = [f64; OUTPUTS];
    type Cache = TableCache;
    type State = state::BogieState;

    fn integer_output(run: Option<&BogieRun>, binding: BogieBinding) -> Option<u64> {
        let BogieBinding::Statistic(which) = binding else {
            return None;
        };
        let stats = run.map(|r| r.simulation.statistics()).unwrap_or_default();
        Some(match which {
            Statistic::AcceptedSteps => stats.accepted_steps,
            Statistic::RejectedSteps => stats.rejected_steps,
            Statistic::RhsEvaluations => stats.rhs_evaluations,
        })
    }

    fn build(
        services: Services<TableCache>,
        settings: &BogieSettings,
        start_time: f64,
    ) -> Result<BogieRun, String> {
        let table = table(services, settings)?;
        let setup = settings.setup_on_track(start_time)?;
        let simulation = setup.build(table).map_err(|e| e.to_string())?;
        Ok(BogieRun {
            simulation,
            safety: OnlineFigures::new(start_time),
        })
    }

    fn start_warnings(run: &BogieRun, settings: &BogieSettings) -> Vec<String> {
        start_warnings(&run.simulation, settings.initial_state)
    }

    fn tune(run: &mut BogieRun, settings: &BogieSettings) -> Result<(), String> {
        run.simulation
            .set_params(settings.params)
            .map_err(|e| e.to_string())
    }

    fn time(run: &BogieRun) -> f64 {
        run.simulation.time()
    }

    /// The spec's quantities, then the track's (0 on the spec's track), then the
    /// running-safety figures.
    fn outputs(run: &BogieRun, costly: bool) -> Result<[f64; OUTPUTS], String> {
        let sim = &run.simulation;
        let (bogie, time, x) = (sim.bogie(), sim.time(), sim.state());
        let snapshot = if costly {
            Snapshot::evaluate(bogie, time, x)
        } else {
            Snapshot::without_contacts(bogie, time, x, &bogie.car_body().at(time))
        };
        let mut out = [0.0; OUTPUTS];
        out[..QUANTITY_COUNT].copy_from_slice(&snapshot.map_err(|e| e.to_string())?.values());
        if let Some(track) = bogie.track_terms(time).map_err(|e| e.to_string())? {
            out[QUANTITY_COUNT..QUANTITY_COUNT + TRACK_OUTPUTS].copy_from_slice(&track.values());
        }
        let safety = QUANTITY_COUNT + TRACK_OUTPUTS;
        out[safety..safety + ONLINE_NAMES.len()].copy_from_slice(&run.safety.current());
        out[safety + ONLINE_NAMES.len()..].copy_from_slice(&run.safety.peaks());
        Ok(out)
    }

    /// The wheel contacts: four table lookups and contact evaluations, most of a report.
    fn costly_output(k: usize) -> bool {
        CONTACT_QUANTITIES.contains(&k)
    }

    fn step(
        run: &mut BogieRun,
        settings: &BogieSettings,
        rates: &[f64; 9],
        now: f64,
        target: f64,
    ) -> StepOutcome {
        let profile = settings.speed_profile(rates[SPEED_SLOT], now);
        let mut car_body_rates = [0.0; 8];
        car_body_rates.copy_from_slice(&rates[CAR_BODY_SLOTS..]);
        let car_body = settings.car_body_input(car_body_rates, now);
        let budget = settings.max_internal_steps;
        let BogieRun {
            simulation: sim,
            safety,
        } = run;
        let result = sim
            .set_speed(profile)
            .and_then(|()| sim.set_car_body(car_body))
            .and_then(|()| sim.set_rails(settings.given_rails(now)))
            .and_then(|()| sim.advance_sampled(target, budget, safety));
        let reached = sim.time();
        let error = match result {
            Ok(()) => {
                let speed = profile.at(reached);
                if speed < LOWEST_VALID_SPEED && profile.at(now) >= LOWEST_VALID_SPEED {
                    return StepOutcome::Warning(format!(
                        "at t = {} s: {}",
                        Figure(reached),
                        low_speed_warning(speed)
                    ));
                }
                return StepOutcome::Ok;
            }
            Err(e) => e,
        };
        let speed_zero = profile.first_non_positive(now, target);
        let (why, ends_the_run) = match (&error, speed_zero) {
            (
                SimulationError::Integration {
                    error:
                        IntegrationError::System {
                            time,
                            error: error @ ModelError::LeftTable { .. },
                        },
                    ..
                },
                _,
            ) => (
                format!("derailment at t = {} s: {error}", Figure(*time)),
                true,
            ),
            (
                SimulationError::Integration {
                    error:
                        IntegrationError::System {
                            time,
                            error: error @ ModelError::NotFinite { .. },
                        },
                    ..
                },
                _,
            ) => (format!("at t = {} s: {error}", Figure(*time)), true),
            (
                SimulationError::Integration {
                    error:
                        IntegrationError::System { .. } | IntegrationError::StepSizeUnderflow { .. },
                    ..
                }
                | SimulationError::StepBudget { .. },
                Some(zero),
            ) => (
                format!(
                    "the speed V(t) (V = {} m/s, ramp_acceleration = {} m/s² from t = {} s, input \
                     derivative {} m/s²) reaches 0 m/s at t = {} s, within this step, and the \
                     model needs V > 0 ({error})",
                    Figure(profile.initial),
                    Figure(profile.ramp_acceleration),
                    Figure(profile.ramp_start),
                    Figure(profile.rate),
                    Figure(zero)
                ),
                true,
            ),
            (
                SimulationError::Integration {
                    error: IntegrationError::StepSizeUnderflow { .. },
                    ..
                },
                None,
            ) => (error.to_string(), false),
            (SimulationError::StepBudget { .. }, None) => (
                format!(
                    "{error}; raise max_internal_steps (now {budget}) or shorten the communication step"
                ),
                false,
            ),
            // A running-safety sample within the step failed (a wheel off the table
            // between two accepted steps): the figures cannot go on, nor the run.
            (SimulationError::Output { .. }, _) => (error.to_string(), true),
            _ => return StepOutcome::Error(error.to_string()),
        };
        StepOutcome::Discard { why, ends_the_run }
    }
}

#[cfg(test)]
mod test_support;

#[cfg(test)]
mod track_tests;

#[cfg(test)]
mod safety_tests;
