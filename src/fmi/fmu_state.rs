//! Serialized FMU states: a self-describing, versioned, checksummed byte format.
//!
//! Layout: magic `CBOGIEST`, format version (u32), the model GUID (u32 length + UTF-8),
//! payload length (u64), payload, FNV-1a-64 checksum of everything before it. All
//! numbers little-endian. The contact table is not stored, only its fingerprint: the
//! state names the table (the `contact_table` setting) and is refused if the table
//! found there differs.

use crate::car_body::{CarBodyInput, CarBodyMotion};
use crate::integrator::{
    IntegratorOptions, IntegratorSnapshot, JacobianSnapshot, Method, Statistics,
};
use crate::model::ModelOptions;
use crate::params::{Parameters, PARAMETERS};
use crate::simulation::InitialState;
use crate::speed::SpeedProfile;
use crate::state::{Body, STATES};

use super::bindings::Settings;
use super::description::GUID;
use super::instance::{Core, Phase};

const MAGIC: &[u8; 8] = b"CBOGIEST";
/// Bumped whenever the payload layout changes.
pub const FORMAT_VERSION: u32 = 3;

/// What a serialized simulation carries besides the table.
pub struct SavedSimulation {
    pub table_fingerprint: u64,
    pub params: Parameters,
    pub speed: SpeedProfile,
    pub options: ModelOptions,
    pub car_body: CarBodyInput,
    pub integrator: IntegratorSnapshot<STATES>,
}

/// A decoded state: the core without its simulation, and the simulation's parts.
pub struct Decoded {
    pub core: Core,
    pub simulation: Option<SavedSimulation>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

#[derive(Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn f64s(&mut self, v: &[f64]) {
        for &x in v {
            self.f64(x);
        }
    }
    fn str(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
    }
    fn option(&mut self, v: Option<f64>) {
        self.bool(v.is_some());
        self.f64(v.unwrap_or(0.0));
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| format!("truncated: needs {n} more bytes at offset {}", self.at))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(format!(
                "invalid boolean byte {other} at offset {}",
                self.at - 1
            )),
        }
    }
    fn u32(&mut self) -> Result<u32, String> {
        let mut b = [0u8; 4];
        b.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(b))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(b))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn f64s<const N: usize>(&mut self) -> Result<[f64; N], String> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.f64()?;
        }
        Ok(out)
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        let bytes = self.take(n)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| "a string is not UTF-8".to_string())
    }
    fn option(&mut self) -> Result<Option<f64>, String> {
        let some = self.bool()?;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
}

fn phase_code(p: Phase) -> u8 {
    match p {
        Phase::Instantiated => 0,
        Phase::InitializationMode => 1,
        Phase::StepComplete => 2,
        Phase::StepFailed => 3,
        Phase::Terminated => 4,
        Phase::Error => 5,
    }
}

fn phase_of(code: u8) -> Result<Phase, String> {
    Ok(match code {
        0 => Phase::Instantiated,
        1 => Phase::InitializationMode,
        2 => Phase::StepComplete,
        3 => Phase::StepFailed,
        4 => Phase::Terminated,
        5 => Phase::Error,
        other => return Err(format!("invalid state code {other}")),
    })
}

fn write_params(w: &mut Writer, p: &Parameters) {
    w.u32(PARAMETERS.len() as u32);
    for info in PARAMETERS {
        w.f64((info.get)(p));
    }
}

fn read_params(r: &mut Reader) -> Result<Parameters, String> {
    let n = r.u32()? as usize;
    if n != PARAMETERS.len() {
        return Err(format!(
            "{n} parameters stored, this model has {}",
            PARAMETERS.len()
        ));
    }
    let mut p = Parameters::default();
    for info in PARAMETERS {
        (info.set)(&mut p, r.f64()?);
    }
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

fn write_speed(w: &mut Writer, s: &SpeedProfile) {
    w.f64s(&[
        s.initial,
        s.rate,
        s.rate_origin,
        s.ramp_acceleration,
        s.ramp_start,
    ]);
}

fn read_speed(r: &mut Reader) -> Result<SpeedProfile, String> {
    let [initial, rate, rate_origin, ramp_acceleration, ramp_start] = r.f64s::<5>()?;
    let s = SpeedProfile {
        initial,
        rate,
        rate_origin,
        ramp_acceleration,
        ramp_start,
    };
    s.validate()?;
    Ok(s)
}

fn write_settings(w: &mut Writer, s: &Settings) {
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
}

fn read_settings(r: &mut Reader) -> Result<Settings, String> {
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
    .all(|v| v.is_finite());
    if !all_finite {
        return Err("a stored setting is not finite".into());
    }
    Ok(Settings {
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
        contact_table,
        max_internal_steps,
        initial_state,
        method,
        car_body,
    })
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

fn read_integrator(r: &mut Reader) -> Result<IntegratorSnapshot<STATES>, String> {
    let method = r.str()?;
    let method = Method::from_name(&method)
        .ok_or_else(|| format!("unknown stored integration method '{method}'"))?;
    let [rtol, atol, max_step] = r.f64s::<3>()?;
    let options = IntegratorOptions {
        rtol,
        atol,
        max_step,
        initial_step: r.option()?,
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
        let matrix = r.f64s::<{ STATES * STATES }>()?.to_vec();
        let time_derivative = r.f64s::<STATES>()?.to_vec();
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
        ));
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

/// The bytes of `core`.
pub fn serialize(core: &Core) -> Vec<u8> {
    let mut p = Writer::default();
    p.u8(phase_code(core.phase));
    write_settings(&mut p, &core.settings);
    p.f64(core.start_time);
    p.option(core.stop_time);
    p.f64(core.speed_rate);
    p.f64s(&core.car_body_rates);
    p.bool(core.terminated);
    p.f64(core.last_successful_time);
    p.bool(core.simulation.is_some());
    if let Some(sim) = &core.simulation {
        let bogie = sim.bogie();
        p.u64(bogie.table().fingerprint());
        write_params(&mut p, bogie.params());
        write_speed(&mut p, bogie.speed());
        p.bool(bogie.options().contact_forces);
        for body in Body::ALL {
            p.bool(bogie.options().is_fixed(body));
        }
        let car_body = bogie.car_body();
        p.f64s(&car_body.at_origin.0);
        p.f64s(&car_body.rates);
        p.f64(car_body.origin);
        write_integrator(&mut p, &sim.integrator().snapshot());
    }
    let mut w = Writer::default();
    w.0.extend_from_slice(MAGIC);
    w.u32(FORMAT_VERSION);
    w.str(GUID);
    w.u64(p.0.len() as u64);
    w.0.extend_from_slice(&p.0);
    let checksum = fnv1a(&w.0);
    w.u64(checksum);
    w.0
}

/// Decodes and checks bytes made by [`serialize`].
pub fn deserialize(bytes: &[u8]) -> Result<Decoded, String> {
    let mut r = Reader { bytes, at: 0 };
    if r.take(MAGIC.len()).ok() != Some(MAGIC.as_slice()) {
        return Err("not a serialized state of this FMU (bad magic)".into());
    }
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "state format version {version}, this FMU reads {FORMAT_VERSION}"
        ));
    }
    let guid = r.str()?;
    if guid != GUID {
        return Err(format!(
            "the state belongs to model {guid}, this FMU is {GUID}"
        ));
    }
    let length = r.u64()? as usize;
    let header = r.at;
    let expected = header.checked_add(length).and_then(|n| n.checked_add(8));
    if expected != Some(bytes.len()) {
        return Err(format!(
            "{} bytes given, the state's header announces {}",
            bytes.len(),
            expected.map_or("an impossible length".to_string(), |n| n.to_string())
        ));
    }
    let mut sum = [0u8; 8];
    sum.copy_from_slice(&bytes[bytes.len() - 8..]);
    if fnv1a(&bytes[..bytes.len() - 8]) != u64::from_le_bytes(sum) {
        return Err("checksum mismatch: the bytes are damaged".into());
    }
    let mut r = Reader {
        bytes: &bytes[..bytes.len() - 8],
        at: header,
    };
    let phase = phase_of(r.u8()?)?;
    let settings = read_settings(&mut r)?;
    let start_time = r.f64()?;
    let stop_time = r.option()?;
    let speed_rate = r.f64()?;
    let car_body_rates = r.f64s::<8>()?;
    if !car_body_rates.iter().all(|v| v.is_finite()) {
        return Err("a stored car-body input derivative is not finite".into());
    }
    let terminated = r.bool()?;
    let last_successful_time = r.f64()?;
    let simulation = if r.bool()? {
        let table_fingerprint = r.u64()?;
        let params = read_params(&mut r)?;
        let speed = read_speed(&mut r)?;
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
        let integrator = read_integrator(&mut r)?;
        Some(SavedSimulation {
            table_fingerprint,
            params,
            speed,
            options,
            car_body,
            integrator,
        })
    } else {
        None
    };
    if r.at != r.bytes.len() {
        return Err(format!(
            "{} unexpected bytes after the state",
            r.bytes.len() - r.at
        ));
    }
    Ok(Decoded {
        core: Core {
            phase,
            settings,
            start_time,
            stop_time,
            speed_rate,
            car_body_rates,
            simulation: None,
            terminated,
            last_successful_time,
        },
        simulation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::description::by_name;
    use crate::fmi::instance::{Instance, Status};

    fn vr(name: &str) -> u32 {
        by_name(name).map(|v| v.value_reference).unwrap_or(u32::MAX)
    }

    /// Every setting, the two added in format 2 included, survives the bytes; a state of
    /// another format version is refused by name.
    #[test]
    fn settings_round_trip_through_the_bytes() {
        let mut instance = Instance::new("t", GUID, None, false).unwrap();
        assert_eq!(
            instance.set_string(&[vr("initial_state")], &["quasi-static"]),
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
        let core = instance.get_state();
        let bytes = serialize(&core);
        let decoded = deserialize(&bytes).unwrap();
        assert_eq!(decoded.core.settings, core.settings);
        assert_eq!(decoded.core.settings.max_internal_steps, 1234);
        assert_eq!(
            decoded.core.settings.initial_state,
            InitialState::QuasiStatic
        );
        assert!(decoded.simulation.is_none());
        // The same bytes again: serialization is a function of the state.
        assert_eq!(serialize(&decoded.core), bytes);
        // A format-1 state (this FMU before the two settings) is refused, not misread.
        let mut old = bytes.clone();
        old[MAGIC.len()..MAGIC.len() + 4].copy_from_slice(&1u32.to_le_bytes());
        let err = deserialize(&old).err().unwrap_or_default();
        assert!(err.contains("format version 1"), "{err}");
    }
}
