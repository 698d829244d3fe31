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
        if &buf[..8] != MAGIC {
            return Err("not a serialized state of this FMU family (bad magic)".into());
        }
        let version = u32::from_le_bytes(buf[8..12].try_into().unwrap());
        if version != FORMAT_VERSION {
            return Err(format!("serialized state format {version}, this FMU reads {FORMAT_VERSION}"));
        }
        let n = u32::from_le_bytes(buf[12..16].try_into().unwrap()) as usize;
        if buf.len() != HEADER + n + TRAILER {
            return Err(format!("length {} does not match the header ({})", buf.len(), HEADER + n + TRAILER));
        }
        let crc = u32::from_le_bytes(buf[HEADER + n..].try_into().unwrap());
        if crc32fast::hash(&buf[..HEADER + n]) != crc {
            return Err("checksum mismatch: the buffer is corrupt".into());
        }
        let (guid, snap): (String, Snapshot<M>) =
            postcard::from_bytes(&buf[HEADER..HEADER + n]).map_err(|e| format!("payload: {e}"))?;
        if guid != M::DESCRIPTION.guid {
            return Err(format!("state of another FMU (GUID {guid})"));
        }
        if !snap.values.fits(M::DESCRIPTION) || !snap.time.is_finite() || !snap.model.state_is_plausible() {
            return Err("state does not fit this model".into());
        }
        Ok(snap)
    }
}
