//! The bogie's part of a serialized FMU state: its settings and its run (the engine's
//! parameters, speed profile, options, car-body input, track and integrator, and the
//! running-safety figures' filters and windows). The
//! contact table is not stored, only its fingerprint: the state names the table (the
//! `contact_table` setting) and is refused if the table found there differs.

use crate::bogie::car_body_port::{CarBodyInput, CarBodyMotion};
use crate::bogie::dampers::{DamperCurve, SecondaryDampers, DAMPER_NAMES};
use crate::bogie::model::{Bogie, ModelOptions};
use crate::bogie::params::{Parameters, PARAMETERS};
use crate::bogie::speed::SpeedProfile;
use crate::bogie::state::{Body, STATES};
use crate::bogie::track_following::{GivenRails, RailSource, TrackFollowing};
use crate::fmi::fmu_state::{
    read_alignment, read_speed, write_alignment, write_speed, Reader, StateError, Writer,
};
use crate::fmi::model::{FmuStatePayload, Services};
use crate::integrator::{
    IntegratorOptions, IntegratorSnapshot, JacobianSnapshot, Method, Statistics,
};
use crate::running_safety::OnlineFigures;
use crate::simulation::{InitialState, Simulation};
use crate::track::irregularities::MeasuredGeometry;
use std::sync::Arc;

use super::bindings::BogieSettings;
use super::{BogieRun, TableCache};

/// What a serialized simulation carries besides the table.
pub struct SavedSimulation {
    pub table_fingerprint: u64,
    pub params: Parameters,
    pub speed: SpeedProfile,
    pub options: ModelOptions,
    pub car_body: CarBodyInput,
    pub track: Option<TrackFollowing>,
    pub dampers: Option<SecondaryDampers>,
    pub integrator: IntegratorSnapshot<STATES>,
    pub safety: OnlineFigures,
}

fn write_params(w: &mut Writer, p: &Parameters) {
    w.u32(PARAMETERS.len() as u32);
    for info in PARAMETERS {
        w.f64((info.get)(p));
    }
}

fn read_params(r: &mut Reader) -> Result<Parameters, StateError> {
    let n = r.u32()? as usize;
    if n != PARAMETERS.len() {
        return Err(format!("{n} parameters stored, this model has {}", PARAMETERS.len()).into());
    }
    let mut p = Parameters::default();
    for info in PARAMETERS {
        (info.set)(&mut p, r.f64()?);
    }
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

fn write_integrator(w: &mut Writer, s: &IntegratorSnapshot<STATES>) {
    w.str(s.method.name());
    w.f64s(&[s.options.rtol, s.options.atol, s.options.max_step]);
    w.option(s.options.initial_step);
    w.f64(s.t);
    w.f64s(&s.y);
    w.f64s(&s.f);
    w.f64s(&[s.h, s.previous_error]);
    w.bool(s.last_rejected);
    w.bool(s.started);
    w.f64s(&[s.t_previous, s.h_previous]);
    for row in &s.dense {
        w.f64s(row);
    }
    w.u64(s.stats.accepted_steps);
    w.u64(s.stats.rejected_steps);
    w.u64(s.stats.rhs_evaluations);
    w.u64(s.stats.jacobian_evaluations);
    w.bool(s.jacobian.is_some());
    if let Some(j) = &s.jacobian {
        w.bool(j.valid);
        w.u64(j.age);
        w.f64s(&j.matrix);
        w.f64s(&j.time_derivative);
    }
}

fn read_integrator(r: &mut Reader) -> Result<IntegratorSnapshot<STATES>, StateError> {
    let method = r.str()?;
    let method = Method::from_name(&method)
        .ok_or_else(|| format!("unknown stored integration method '{method}'"))?;
    let [rtol, atol, max_step] = r.f64s::<3>()?;
    let options = IntegratorOptions {
        rtol,
        atol,
        max_step,
        initial_step: r.option()?,
        // The FMU bounds its steps by max_internal_steps, stored with the settings.
        ..IntegratorOptions::default()
    };
    options.validate()?;
    let t = r.f64()?;
    let y = r.f64s::<STATES>()?;
    let f = r.f64s::<STATES>()?;
    let [h, previous_error] = r.f64s::<2>()?;
    let last_rejected = r.bool()?;
    let started = r.bool()?;
    let [t_previous, h_previous] = r.f64s::<2>()?;
    let mut dense = [[0.0; STATES]; 5];
    for row in &mut dense {
        *row = r.f64s::<STATES>()?;
    }
    let stats = Statistics {
        accepted_steps: r.u64()?,
        rejected_steps: r.u64()?,
        rhs_evaluations: r.u64()?,
        jacobian_evaluations: r.u64()?,
    };
    let jacobian = if r.bool()? {
        let valid = r.bool()?;
        let age = r.u64()?;
        let matrix = r.f64_vec(STATES * STATES)?;
        let time_derivative = r.f64_vec(STATES)?;
        if !matrix.iter().chain(&time_derivative).all(|v| v.is_finite()) {
            return Err("the stored Jacobian is not finite".into());
        }
        Some(JacobianSnapshot {
            valid,
            age,
            matrix,
            time_derivative,
        })
    } else {
        None
    };
    if jacobian.is_some() != (method == Method::Ros34pw2) {
        return Err(format!(
            "the stored {method} state {} a Jacobian",
            if jacobian.is_some() {
                "carries"
            } else {
                "lacks"
            }
        )
        .into());
    }
    let finite = [t, h, previous_error, t_previous, h_previous]
        .iter()
        .chain(&y)
        .chain(&f)
        .chain(dense.iter().flatten())
        .all(|v| v.is_finite());
    if !finite || !(h > 0.0) {
        return Err("the stored integrator state is not finite".into());
    }
    Ok(IntegratorSnapshot {
        method,
        options,
        t,
        y,
        f,
        h,
        previous_error,
        last_rejected,
        started,
        t_previous,
        h_previous,
        dense,
        stats,
        jacobian,
    })
}

/// The curves in place of the spec's dampers: a flag, then for each of D1, D2, D3 a flag
/// and its points and final slope.
fn write_dampers(w: &mut Writer, dampers: Option<&SecondaryDampers>) {
    w.bool(dampers.is_some());
    let Some(d) = dampers else {
        return;
    };
    for curve in [&d.vertical, &d.lateral, &d.yaw] {
        w.bool(curve.is_some());
        if let Some(c) = curve {
            w.u32(c.points().len() as u32);
            for &(v, f) in c.points() {
                w.f64s(&[v, f]);
            }
            w.f64(c.final_slope());
        }
    }
}

fn read_dampers(r: &mut Reader) -> Result<Option<SecondaryDampers>, StateError> {
    if !r.bool()? {
        return Ok(None);
    }
    let mut curves = [None, None, None];
    for (curve, name) in curves.iter_mut().zip(DAMPER_NAMES) {
        if !r.bool()? {
            continue;
        }
        let n = r.u32()? as usize;
        // Each point takes 16 bytes: a count beyond what is left is a damaged state.
        if n > r.remaining() / 16 {
            return Err(format!("the saved damper {name} claims {n} points").into());
        }
        let points = (0..n)
            .map(|_| r.f64s::<2>().map(|[v, f]| (v, f)))
            .collect::<Result<Vec<_>, _>>()?;
        let slope = r.f64()?;
        *curve = Some(
            DamperCurve::from_parts(&points, slope)
                .map_err(|e| format!("the saved damper {name}: {e}"))?,
        );
    }
    let [vertical, lateral, yaw] = curves;
    Ok(Some(SecondaryDampers {
        vertical,
        lateral,
        yaw,
    }))
}

/// The rails the track carries: 0 on the design track, 1 and the geometry's rows, 2 and
/// a master's rails.
fn write_rails(w: &mut Writer, rails: Option<&RailSource>) {
    match rails {
        None => w.u32(0),
        Some(RailSource::Geometry(geometry)) => {
            w.u32(1);
            w.u32(geometry.rows().len() as u32);
            for row in geometry.rows() {
                w.f64s(&row);
            }
        }
        Some(RailSource::Given(given)) => {
            w.u32(2);
            w.f64(given.time);
            for channels in given.values.iter().chain(&given.rates) {
                w.f64s(channels);
            }
        }
    }
}

fn read_rails(r: &mut Reader) -> Result<Option<RailSource>, StateError> {
    match r.u32()? {
        0 => Ok(None),
        1 => {
            let n = r.u32()? as usize;
            // 40 bytes a row: a count beyond what is left is a damaged state.
            if n > r.remaining() / 40 {
                return Err(format!("the saved irregularities claim {n} rows").into());
            }
            let rows = (0..n)
                .map(|_| r.f64s::<5>())
                .collect::<Result<Vec<_>, _>>()?;
            let geometry = MeasuredGeometry::from_rows(&rows)
                .map_err(|e| format!("the saved irregularities: {e}"))?;
            Ok(Some(RailSource::Geometry(Arc::new(geometry))))
        }
        2 => {
            let time = r.f64()?;
            let mut given = GivenRails {
                time,
                ..GivenRails::default()
            };
            for channels in given.values.iter_mut().chain(given.rates.iter_mut()) {
                *channels = r.f64s::<4>()?;
            }
            let all = [time]
                .into_iter()
                .chain(given.values.iter().chain(&given.rates).flatten().copied());
            if !all.into_iter().all(f64::is_finite) {
                return Err("the saved rails are not finite".into());
            }
            Ok(Some(RailSource::Given(given)))
        }
        kind => Err(format!("the saved rails are of an unknown kind {kind}").into()),
    }
}

/// The bogie FMU's part of a serialized FMU state.
pub struct BogieState;

impl FmuStatePayload for BogieState {
    const MAGIC: &'static [u8; 8] = b"CBOGIEST";
    const FORMAT: u32 = 8;
    type Settings = BogieSettings;
    type Run = BogieRun;
    type Cache = TableCache;
    type Saved = SavedSimulation;

    fn write_settings(w: &mut Writer, s: &BogieSettings) {
        w.f64(s.speed);
        write_params(w, &s.params);
        for body in &s.disturbances {
            w.f64s(body);
        }
        w.f64s(&[
            s.ramp_acceleration,
            s.ramp_start_time,
            s.rel_tol,
            s.abs_tol,
            s.max_step,
        ]);
        w.bool(s.contact_forces);
        for &f in &s.fixed {
            w.bool(f);
        }
        w.str(&s.contact_table);
        w.u64(s.max_internal_steps);
        w.str(s.initial_state.name());
        w.str(s.method.name());
        w.f64s(&s.car_body.0);
        w.str(&s.track_file);
        w.f64s(&s.track);
        for rails in &s.rails {
            w.f64s(rails);
        }
        w.str(&s.dampers_file);
        w.bool(s.car_body_share);
    }

    fn read_settings(r: &mut Reader) -> Result<BogieSettings, StateError> {
        let speed = r.f64()?;
        let params = read_params(r)?;
        let disturbances = [r.f64s::<3>()?, r.f64s::<3>()?, r.f64s::<3>()?];
        let [ramp_acceleration, ramp_start_time, rel_tol, abs_tol, max_step] = r.f64s::<5>()?;
        let contact_forces = r.bool()?;
        let fixed = [r.bool()?, r.bool()?, r.bool()?];
        let contact_table = r.str()?;
        let max_internal_steps = r.u64()?;
        if max_internal_steps == 0 {
            return Err("the stored max_internal_steps is 0".into());
        }
        let initial_state = r.str()?;
        let initial_state = InitialState::from_name(&initial_state)
            .ok_or_else(|| format!("unknown stored initial_state '{initial_state}'"))?;
        let method = r.str()?;
        let method = Method::from_name(&method)
            .ok_or_else(|| format!("unknown stored integration_method '{method}'"))?;
        let car_body = CarBodyMotion(r.f64s::<8>()?);
        let track_file = r.str()?;
        let track = r.f64s::<5>()?;
        let rails = [r.f64s::<8>()?, r.f64s::<8>()?];
        let dampers_file = r.str()?;
        let car_body_share = r.bool()?;
        let all_finite = [
            speed,
            ramp_acceleration,
            ramp_start_time,
            rel_tol,
            abs_tol,
            max_step,
        ]
        .iter()
        .chain(disturbances.iter().flatten())
        .chain(&car_body.0)
        .chain(&track)
        .chain(rails.iter().flatten())
        .all(|v| v.is_finite());
        if !all_finite {
            return Err("a stored setting is not finite".into());
        }
        Ok(BogieSettings {
            speed,
            params,
            disturbances,
            ramp_acceleration,
            ramp_start_time,
            rel_tol,
            abs_tol,
            max_step,
            contact_forces,
            fixed,
            car_body_share,
            contact_table,
            max_internal_steps,
            initial_state,
            method,
            car_body,
            rails,
            track_file,
            track,
            dampers_file,
        })
    }

    fn save(p: &mut Writer, run: &BogieRun) {
        let sim = &run.simulation;
        let bogie = sim.bogie();
        p.u64(bogie.table().fingerprint());
        write_params(p, bogie.params());
        write_speed(p, bogie.speed());
        p.bool(bogie.options().contact_forces);
        for body in Body::ALL {
            p.bool(bogie.options().is_fixed(body));
        }
        let car_body = bogie.car_body();
        p.f64s(&car_body.at_origin.0);
        p.f64s(&car_body.rates);
        p.f64(car_body.origin);
        // The track itself, not its file: a state restores what it was computed on.
        p.bool(bogie.track().is_some());
        if let Some(track) = bogie.track() {
            write_alignment(p, &track.alignment);
            p.f64s(&[track.origin_distance, track.origin_time]);
            p.bool(track.car_body_share);
            write_rails(p, track.rails.as_ref());
        }
        write_dampers(p, bogie.dampers().map(|d| d.as_ref()));
        write_integrator(p, &sim.integrator().snapshot());
        let safety = run.safety.to_values();
        p.u64(safety.len() as u64);
        p.f64s(&safety);
    }

    fn read_saved(r: &mut Reader) -> Result<SavedSimulation, StateError> {
        let table_fingerprint = r.u64()?;
        let params = read_params(r)?;
        let speed = read_speed(r)?;
        let mut options = ModelOptions {
            contact_forces: r.bool()?,
            ..ModelOptions::default()
        };
        for body in Body::ALL {
            options.set_fixed(body, r.bool()?);
        }
        let car_body = CarBodyInput {
            at_origin: CarBodyMotion(r.f64s::<8>()?),
            rates: r.f64s::<8>()?,
            origin: r.f64()?,
        };
        car_body.validate()?;
        let track = if r.bool()? {
            let alignment = read_alignment(r)?;
            let [origin_distance, origin_time] = r.f64s::<2>()?;
            if !(origin_distance.is_finite() && origin_time.is_finite()) {
                return Err("the saved track's origin is not finite".into());
            }
            let car_body_share = r.bool()?;
            Some(TrackFollowing {
                alignment: Arc::new(alignment),
                origin_distance,
                origin_time,
                car_body_share,
                rails: read_rails(r)?,
            })
        } else {
            None
        };
        let dampers = read_dampers(r)?;
        let integrator = read_integrator(r)?;
        let n = r.u64()?;
        // Each number takes 8 bytes: a count beyond what is left is a damaged state,
        // refused before anything is allocated for it.
        if n > (r.remaining() / 8) as u64 {
            return Err(format!("the saved running-safety figures claim {n} numbers").into());
        }
        let safety = OnlineFigures::from_values(&r.f64_vec(n as usize)?)?;
        Ok(SavedSimulation {
            table_fingerprint,
            params,
            speed,
            options,
            car_body,
            track,
            dampers,
            integrator,
            safety,
        })
    }

    /// The table is not in the bytes: load the one the state names and make sure it is
    /// the table the state was computed with.
    fn restore(
        services: Services<TableCache>,
        settings: &BogieSettings,
        saved: SavedSimulation,
    ) -> Result<BogieRun, String> {
        let table = super::table(services, settings)
            .map_err(|e| format!("the contact table of the state cannot be loaded: {e}"))?;
        if table.fingerprint() != saved.table_fingerprint {
            return Err("the state was computed with a different contact table".into());
        }
        let mut bogie = Bogie::new(saved.params, table, saved.speed, saved.options)
            .map_err(|e| e.to_string())?;
        bogie
            .set_car_body(saved.car_body)
            .map_err(|e| e.to_string())?;
        bogie.set_track(saved.track).map_err(|e| e.to_string())?;
        bogie.set_dampers(saved.dampers.map(Arc::new));
        Ok(BogieRun {
            simulation: Simulation::restore(bogie, &saved.integrator)?,
            safety: saved.safety,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::BogieFmu;
    use super::*;
    use crate::fmi::description::BOGIE;
    use crate::fmi::fmu_state::{deserialize, serialize};
    use crate::fmi::instance::{Instance, Slave, Status};

    fn vr(name: &str) -> u32 {
        BOGIE
            .by_name(name)
            .map(|v| v.value_reference)
            .unwrap_or(u32::MAX)
    }

    /// Every setting, the two added in format 2 included, survives the bytes; a state of
    /// another format version is refused by name.
    #[test]
    fn settings_round_trip_through_the_bytes() {
        let mut instance = Instance::<BogieFmu>::new(BOGIE.guid, None, false).unwrap();
        assert_eq!(
            instance.set_string(&[vr("initial_state")], &[c"quasi-static"]),
            Status::Ok
        );
        assert_eq!(
            instance.set_integer(&[vr("max_internal_steps")], &[1234]),
            Status::Ok
        );
        assert_eq!(
            instance.set_real(&[vr("rear.psi_start"), vr("k1")], &[-2e-4, 1.9e6]),
            Status::Ok
        );
        let core = instance.core();
        let bytes = serialize(core);
        let (decoded, simulation) = deserialize::<BogieFmu>(&bytes).unwrap();
        assert_eq!(decoded.settings(), core.settings());
        assert_eq!(decoded.settings().max_internal_steps, 1234);
        assert_eq!(decoded.settings().initial_state, InitialState::QuasiStatic);
        assert!(simulation.is_none());
        // The same bytes again: serialization is a function of the state.
        assert_eq!(serialize(&decoded), bytes);
        // A format-1 state (this FMU before the two settings) is refused, not misread.
        let mut old = bytes.clone();
        let magic = BogieState::MAGIC.len();
        old[magic..magic + 4].copy_from_slice(&1u32.to_le_bytes());
        let err = deserialize::<BogieFmu>(&old).err();
        assert_eq!(
            err,
            Some(StateError::FormatVersion {
                found: 1,
                reads: BogieState::FORMAT
            })
        );
    }
}
