//! FMU states (fmi2GetFMUstate / fmi3GetFMUState and friends) and their serialized form.
//!
//! Serialized format, version 1 (documented in docs/state-format.md):
//!
//! | bytes        | content                                                        |
//! |--------------|----------------------------------------------------------------|
//! | 0..8         | magic `b"SHSMCFMU"`                                            |
//! | 8..12        | format version, u32 little-endian (1)                          |
//! | 12..16       | payload length n, u32 little-endian                            |
//! | 16..16+n     | payload: postcard encoding of (GUID, [`Snapshot`])             |
//! | 16+n..20+n   | CRC-32 (IEEE) of bytes 0..16+n, u32 little-endian              |
//!
//! The payload holds plain data only (no pointers): the FMI state, the time, every variable value
//! and the model's own state, so a state restores bit-identically in another process. A buffer
//! of another length, version, checksum or GUID is rejected.

use super::description::Values;
use super::model::Model;
pub use super::state::{Fsm, Interface};
use serde::{Deserialize, Serialize};

pub const MAGIC: &[u8; 8] = b"SHSMCFMU";
/// Bumped whenever the payload changes (docs/state-format.md, "Compatibility", has the history).
/// 4: HsmcController has a 45th variable (law2_dither_acc); buffers of earlier versions, written
/// by builds with another payload, are refused instead of being misread.
/// 5: law 2's disturbance identifier (its sample window, a variable-length vector) and the clock
/// in HsmcController's state, and a 46th variable (law2_swing_gate).
/// 6: the interface (Co-Simulation or Model Exchange) first in the snapshot; SphericalRobot's
/// derivative variables der_p .. der_alpha, its event indicator and `time` (40 variables),
/// HsmcController's `time` (47).
/// 7: law 2's identifier keeps the sums of its k-error fit ((L20b), `torque_fit`).
/// 8: the times Model Exchange may not go back past (the last event, the last two completed
/// integrator steps), after the time.
pub const FORMAT_VERSION: u32 = 8;
const HEADER: usize = 16;
const TRAILER: usize = 4;

/// Everything an FMU state holds.
#[derive(Clone, Serialize, Deserialize)]
#[serde(bound = "M: Model")]
pub struct Snapshot<M: Model> {
    /// A state is restored only into an instance of the same interface.
    pub interface: Interface,
    pub fsm: Fsm,
    pub time: f64,
    /// Model Exchange: fmi3SetTime may not go back past these (FMI 3.0.2 section 3.2.1).
    pub event_time: f64,
    pub step_times: [f64; 2],
    pub dirty: bool,
    pub values: Values,
    pub model: M,
}

impl<M: Model> Snapshot<M> {
    pub fn encode(&self) -> Result<Vec<u8>, String> {
        let payload = postcard::to_stdvec(&(M::DESCRIPTION.guid, self)).map_err(|e| e.to_string())?;
        let n = u32::try_from(payload.len()).map_err(|_| "state too large".to_string())?;
        let mut out = Vec::with_capacity(HEADER + payload.len() + TRAILER);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&n.to_le_bytes());
        out.extend_from_slice(&payload);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        Ok(out)
    }

    pub fn decode(buf: &[u8]) -> Result<Self, String> {
        if buf.len() < HEADER + TRAILER {
            return Err(format!("{} bytes is too short for a serialized state", buf.len()));
        }
        if buf.get(..8) != Some(MAGIC.as_slice()) {
            return Err("not a serialized state of this FMU family (bad magic)".into());
        }
        let version = le_u32(buf, 8).ok_or("no format version")?;
        if version != FORMAT_VERSION {
            return Err(format!("serialized state format {version}, this FMU reads {FORMAT_VERSION}"));
        }
        let n = le_u32(buf, 12).ok_or("no payload length")? as usize;
        let framed = n.checked_add(HEADER + TRAILER);
        if framed != Some(buf.len()) {
            return Err(format!("length {} does not match the header ({HEADER} + {n} + {TRAILER})", buf.len()));
        }
        let (body, trailer) = buf.split_at_checked(HEADER + n).ok_or("no checksum")?;
        if le_u32(trailer, 0) != Some(crc32fast::hash(body)) {
            return Err("checksum mismatch: the buffer is corrupt".into());
        }
        let payload = body.get(HEADER..).ok_or("no payload")?;
        let (guid, snap): (String, Snapshot<M>) = postcard::from_bytes(payload).map_err(|e| format!("payload: {e}"))?;
        if guid != M::DESCRIPTION.guid {
            return Err(format!("state of another FMU (GUID {guid})"));
        }
        snap.check(M::DESCRIPTION)?;
        Ok(snap)
    }

    /// A state read from bytes is untrusted input: it is held to the checks the same values would
    /// meet through the API, and refused whole, naming the first field that fails. Every Real is
    /// finite (no call of the API stores a non-finite one: setReal refuses them, a non-finite
    /// result is refused when it is read); inputs and parameters are within their XML `min`/`max`,
    /// as setReal and setInteger require; the FMI state is one of the interface's; the times are
    /// finite (the Model Exchange bounds finite or -inf, none yet); the model's own memory is
    /// plausible ([`Model::state_is_plausible`]). Calculated parameters are not trusted: setting
    /// the state marks the parameters changed, so the model derives them again.
    pub fn check(&self, md: &super::description::ModelDescription) -> Result<(), String> {
        use super::description::{Causality, VarType};
        if !self.values.fits(md) {
            return Err(format!("the state's values do not fit this model ({} variables)", md.variables.len()));
        }
        let ok_states: &[Fsm] = match self.interface {
            Interface::CoSimulation => &[Fsm::Instantiated, Fsm::InitializationMode, Fsm::StepComplete, Fsm::StepFailed, Fsm::Terminated, Fsm::Error],
            Interface::ModelExchange => &[Fsm::Instantiated, Fsm::InitializationMode, Fsm::EventMode, Fsm::ContinuousTimeMode, Fsm::Terminated, Fsm::Error],
        };
        if !ok_states.contains(&self.fsm) {
            return Err(format!("the state's FMI state {:?} is not one of a {:?} instance", self.fsm, self.interface));
        }
        if !self.time.is_finite() {
            return Err(format!("the state's time {} is not finite", self.time));
        }
        for (what, t) in [("last event", self.event_time), ("second-last step", self.step_times[0]), ("last step", self.step_times[1])] {
            if !(t.is_finite() || t == f64::NEG_INFINITY) || t > self.time {
                return Err(format!("the state's time of the {what} {t} is not a time before {}", self.time));
            }
        }
        for (k, v) in md.variables.iter().enumerate() {
            let settable = matches!(v.causality, Causality::Input | Causality::Parameter);
            let x = match v.var_type {
                VarType::Real => self.values.real_at(k as u32),
                VarType::Integer => self.values.integer_at(k as u32) as f64,
                VarType::Boolean => continue,
            };
            if !x.is_finite() {
                return Err(format!("the state's {} = {x} is not a finite number", v.name));
            }
            if settable && (x < v.min || x > v.max) {
                return Err(format!("the state's {} = {x} is outside [{}, {}]", v.name, v.min, v.max));
            }
        }
        if !self.model.state_is_plausible() {
            return Err(format!("the state's model memory of {} is not plausible", md.model_identifier));
        }
        Ok(())
    }
}

/// The little-endian u32 at `at` in `buf`, if the buffer holds one there.
fn le_u32(buf: &[u8], at: usize) -> Option<u32> {
    let bytes: [u8; 4] = buf.get(at..at.checked_add(4)?)?.try_into().ok()?;
    Some(u32::from_le_bytes(bytes))
}
