//! Serialized FMU states: a self-describing, versioned, checksummed byte format, the
//! same envelope for every FMU of the crate.
//!
//! Layout: the model's magic (8 bytes), its format version (u32), its GUID (u32 length +
//! UTF-8), payload length (u64), payload, FNV-1a-64 checksum of everything before it. All
//! numbers little-endian. The payload: the phase, the model's settings, start and stop
//! time, the input derivatives, the terminated flag, the last successful time, and the
//! run if there is one, each model writing its own settings and run.

use thiserror::Error;

use crate::bogie::speed::SpeedProfile;
use crate::track::Alignment;

use super::instance::{Core, Phase, RunSlot};
use super::model::{FmuModel, FmuStatePayload};

/// What a model's serialized run decodes to.
type Saved<M> = <<M as FmuModel>::State as FmuStatePayload>::Saved;

/// Why bytes are not a state this FMU can restore. Each says what is wrong and where;
/// the FMI layer logs it with the call that was given the bytes.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StateError {
    #[error("not a serialized state of {model} (bad magic)")]
    NotOfThisModel { model: &'static str },
    #[error("state format version {found}, this FMU reads {reads}")]
    FormatVersion { found: u32, reads: u32 },
    #[error("the state belongs to model {found}, this FMU is {guid}")]
    OtherGuid { found: String, guid: &'static str },
    #[error(
        "{given} bytes given, the state's header announces {}",
        announced.map_or("an impossible length".to_string(), |n| n.to_string())
    )]
    Length {
        given: usize,
        announced: Option<usize>,
    },
    #[error("checksum mismatch: the bytes are damaged")]
    Checksum,
    #[error("truncated: needs {needed} more bytes at offset {offset}")]
    Truncated { needed: usize, offset: usize },
    #[error("invalid boolean byte {byte} at offset {offset}")]
    Boolean { byte: u8, offset: usize },
    #[error("a string is not UTF-8")]
    NotUtf8,
    #[error("invalid state code {0}")]
    PhaseCode(u8),
    #[error("{0} unexpected bytes after the state")]
    TrailingBytes(usize),
    /// A stored value the model cannot run with (its own checks: a non-finite setting,
    /// a parameter out of range, another contact table).
    #[error("{0}")]
    Content(String),
}

impl From<String> for StateError {
    fn from(why: String) -> Self {
        Self::Content(why)
    }
}

impl From<&str> for StateError {
    fn from(why: &str) -> Self {
        Self::Content(why.to_string())
    }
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
pub struct Writer(Vec<u8>);

impl Writer {
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    pub fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        for &x in v {
            self.f64(x);
        }
    }
    pub fn str(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
    }
    pub fn option(&mut self, v: Option<f64>) {
        self.bool(v.is_some());
        self.f64(v.unwrap_or(0.0));
    }
}

pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], StateError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or(StateError::Truncated {
                needed: n,
                offset: self.at,
            })?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    pub fn u8(&mut self) -> Result<u8, StateError> {
        Ok(self.take(1)?[0])
    }
    /// The bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }
    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            byte => Err(StateError::Boolean {
                byte,
                offset: self.at - 1,
            }),
        }
    }
    pub fn u32(&mut self) -> Result<u32, StateError> {
        let mut b = [0u8; 4];
        b.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(b))
    }
    pub fn u64(&mut self) -> Result<u64, StateError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(b))
    }
    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn f64s<const N: usize>(&mut self) -> Result<[f64; N], StateError> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.f64()?;
        }
        Ok(out)
    }
    /// `n` values into the heap: a Jacobian's N × N would take that much of the
    /// master's stack as an array.
    pub fn f64_vec(&mut self, n: usize) -> Result<Vec<f64>, StateError> {
        (0..n).map(|_| self.f64()).collect()
    }
    pub fn str(&mut self) -> Result<String, StateError> {
        let n = self.u32()? as usize;
        let bytes = self.take(n)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| StateError::NotUtf8)
    }
    pub fn option(&mut self) -> Result<Option<f64>, StateError> {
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

fn phase_of(code: u8) -> Result<Phase, StateError> {
    Ok(match code {
        0 => Phase::Instantiated,
        1 => Phase::InitializationMode,
        2 => Phase::StepComplete,
        3 => Phase::StepFailed,
        4 => Phase::Terminated,
        5 => Phase::Error,
        other => return Err(StateError::PhaseCode(other)),
    })
}

/// The bytes of `core`.
pub fn serialize<M: FmuModel>(core: &Core<M>) -> Vec<u8> {
    let mut p = Writer::default();
    p.u8(phase_code(core.phase));
    M::State::write_settings(&mut p, &core.settings);
    p.f64(core.start_time);
    p.option(core.stop_time);
    p.f64s(core.rates.as_ref());
    p.bool(core.terminated);
    p.f64(core.last_successful_time);
    p.bool(core.run.is_some());
    if let Some(run) = core.run.get() {
        M::State::save(&mut p, run);
    }
    let description = M::DESCRIPTION;
    let mut w = Writer::default();
    w.0.extend_from_slice(M::State::MAGIC);
    w.u32(M::State::FORMAT);
    w.str(description.guid);
    w.u64(p.0.len() as u64);
    w.0.extend_from_slice(&p.0);
    let checksum = fnv1a(&w.0);
    w.u64(checksum);
    w.0
}

/// Decodes and checks bytes made by [`serialize`]: the core without its run, and the
/// run's decoded parts for [`FmuStatePayload::restore`].
pub fn deserialize<M: FmuModel>(bytes: &[u8]) -> Result<(Core<M>, Option<Saved<M>>), StateError> {
    let description = M::DESCRIPTION;
    let mut r = Reader { bytes, at: 0 };
    if r.take(M::State::MAGIC.len()).ok() != Some(M::State::MAGIC.as_slice()) {
        return Err(StateError::NotOfThisModel {
            model: description.model_identifier,
        });
    }
    let version = r.u32()?;
    if version != M::State::FORMAT {
        return Err(StateError::FormatVersion {
            found: version,
            reads: M::State::FORMAT,
        });
    }
    let guid = r.str()?;
    if guid != description.guid {
        return Err(StateError::OtherGuid {
            found: guid,
            guid: description.guid,
        });
    }
    let length = r.u64()? as usize;
    let header = r.at;
    let expected = header.checked_add(length).and_then(|n| n.checked_add(8));
    if expected != Some(bytes.len()) {
        return Err(StateError::Length {
            given: bytes.len(),
            announced: expected,
        });
    }
    let mut sum = [0u8; 8];
    sum.copy_from_slice(&bytes[bytes.len() - 8..]);
    if fnv1a(&bytes[..bytes.len() - 8]) != u64::from_le_bytes(sum) {
        return Err(StateError::Checksum);
    }
    let mut r = Reader {
        bytes: &bytes[..bytes.len() - 8],
        at: header,
    };
    let phase = phase_of(r.u8()?)?;
    let settings = M::State::read_settings(&mut r)?;
    let start_time = r.f64()?;
    let stop_time = r.option()?;
    let mut rates = M::Rates::default();
    for rate in rates.as_mut() {
        *rate = r.f64()?;
    }
    if !rates.as_ref().iter().all(|v| v.is_finite()) {
        return Err("a stored input derivative is not finite".into());
    }
    let terminated = r.bool()?;
    let last_successful_time = r.f64()?;
    let saved = if r.bool()? {
        Some(M::State::read_saved(&mut r)?)
    } else {
        None
    };
    if r.at != r.bytes.len() {
        return Err(StateError::TrailingBytes(r.bytes.len() - r.at));
    }
    let core = Core {
        phase,
        settings,
        start_time,
        stop_time,
        rates,
        run: RunSlot::empty(),
        terminated,
        last_successful_time,
    };
    Ok((core, saved))
}

/// A speed profile, as the bogie's and the car body's states keep it.
pub(crate) fn write_speed(w: &mut Writer, s: &SpeedProfile) {
    w.f64s(&[
        s.initial,
        s.rate,
        s.rate_origin,
        s.ramp_acceleration,
        s.ramp_start,
    ]);
}

pub(crate) fn read_speed(r: &mut Reader) -> Result<SpeedProfile, StateError> {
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

/// A track's alignment, its corners themselves, not its file: a state restores what it
/// was computed on.
pub(crate) fn write_alignment(w: &mut Writer, alignment: &Alignment) {
    let corners = alignment.corners();
    w.u32(corners.len() as u32);
    for c in corners {
        w.f64s(c);
    }
}

pub(crate) fn read_alignment(r: &mut Reader) -> Result<Alignment, StateError> {
    let n = r.u32()? as usize;
    // Each corner takes 24 bytes: a count beyond what is left is a damaged state,
    // refused before anything is allocated for it.
    if n > r.remaining() / 24 {
        return Err(format!("the saved track claims {n} corners").into());
    }
    let corners = (0..n)
        .map(|_| r.f64s::<3>())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Alignment::from_saved(corners)?)
}
