//! The byte format of a serialised FMU state: a header that names the format and the FMU
//! (by its FMI 2.0 GUID or FMI 3.0 instantiationToken, so a state restores only into an
//! instance of the same FMU and version),
//! the payload's length and CRC-32, then the payload (postcard). Anything truncated,
//! oversized, corrupted or from another FMU is rejected whole.
#![forbid(unsafe_code)]

use thiserror::Error;

use super::instance::ModelState;
use super::run::{self, Run};
use super::state_machine::MachineState;
use crate::variables::Fmu;

const MAGIC: &[u8; 4] = b"WMRS";
// 3: the String parameters' texts and a table run's parsed samples with their cursor.
const FORMAT_VERSION: u32 = 3;
const GUID_LEN: usize = 38;
const HEADER_LEN: usize = 4 + 4 + GUID_LEN + 4 + 4;

/// Why bytes are not a state of this FMU.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum DecodeError {
    /// Shorter than the header or than the length it declares.
    #[error("{0} bytes is too short (the header alone has {HEADER_LEN})")]
    Truncated(usize),
    /// Not this format.
    #[error("it does not start with the WmrTracking state marker")]
    Magic,
    /// A format this build cannot read.
    #[error("format version {0} is not {FORMAT_VERSION}")]
    Version(u32),
    /// Made by another FMU or another build of this one.
    #[error("it was made by an FMU with GUID {0}, not {1}")]
    Guid(String, &'static str),
    /// Length field disagrees with the size.
    #[error("the header declares a {declared}-byte payload but {actual} bytes follow")]
    Length {
        /// What the header says.
        declared: usize,
        /// What is there.
        actual: usize,
    },
    /// Checksum mismatch.
    #[error("the checksum does not match (corrupted bytes)")]
    Checksum,
    /// The payload does not decode.
    #[error("the payload does not decode: {0}")]
    Payload(String),
    /// Decodes, but describes an impossible state.
    #[error("the state is inconsistent: {0}")]
    Inconsistent(String),
}

/// Serialises a state of an instance whose description carries `token`.
pub fn encode(state: &ModelState, token: &'static str) -> Vec<u8> {
    let payload = postcard::to_stdvec(state).expect("a model state always serialises");
    let mut bytes = Vec::with_capacity(HEADER_LEN + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(guid_bytes(token));
    bytes.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    bytes
}

fn guid_bytes(token: &'static str) -> &'static [u8] {
    let guid = token.as_bytes();
    debug_assert_eq!(guid.len(), GUID_LEN);
    guid
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(bytes[at..at + 4].try_into().expect("four bytes"))
}

/// Parses and checks serialised bytes for an instance of `fmu` whose description carries
/// `token`.
pub fn decode(bytes: &[u8], fmu: Fmu, token: &'static str) -> Result<ModelState, DecodeError> {
    if bytes.len() < HEADER_LEN {
        return Err(DecodeError::Truncated(bytes.len()));
    }
    if &bytes[..4] != MAGIC {
        return Err(DecodeError::Magic);
    }
    let version = u32_at(bytes, 4);
    if version != FORMAT_VERSION {
        return Err(DecodeError::Version(version));
    }
    let guid = &bytes[8..8 + GUID_LEN];
    if guid != guid_bytes(token) {
        return Err(DecodeError::Guid(
            String::from_utf8_lossy(guid).into_owned(),
            token,
        ));
    }
    let declared = u32_at(bytes, 8 + GUID_LEN) as usize;
    let payload = &bytes[HEADER_LEN..];
    if declared != payload.len() {
        return Err(DecodeError::Length {
            declared,
            actual: payload.len(),
        });
    }
    if crc32fast::hash(payload) != u32_at(bytes, 12 + GUID_LEN) {
        return Err(DecodeError::Checksum);
    }
    let state: ModelState =
        postcard::from_bytes(payload).map_err(|e| DecodeError::Payload(e.to_string()))?;
    check(&state, fmu)?;
    Ok(state)
}

/// Rules every state this FMU can reach obeys.
fn check(state: &ModelState, fmu: Fmu) -> Result<(), DecodeError> {
    let inconsistent = |what: String| Err(DecodeError::Inconsistent(what));
    if matches!(
        state.machine,
        MachineState::Fatal | MachineState::StepInProgress | MachineState::StepCanceled
    ) {
        return inconsistent(format!("state {} is never saved", state.machine.name()));
    }
    if let Some(simulation) = &state.simulation {
        let kind = match simulation {
            Run::Tracking(_) | Run::SampledTracking(_) => Fmu::Tracking,
            Run::Controller(_) => Fmu::Controller,
            Run::Plant(_) => Fmu::Plant,
        };
        if kind != fmu {
            return inconsistent(format!("it holds a run of {}", kind.model_identifier()));
        }
        if let Err(e) = simulation.params().validate_for(fmu) {
            return inconsistent(e.to_string());
        }
        if *simulation.params() != state.params {
            return inconsistent("the run's parameters differ from the instance's".to_owned());
        }
        if simulation.quantities().iter().any(|v| !v.is_finite()) {
            return inconsistent("a state variable is not finite".to_owned());
        }
        // The table a run follows is the instance's text, parsed: the same knots.
        let expected = run::parsed_table(fmu, &state.params, &state.texts)
            .map_err(DecodeError::Inconsistent)?;
        let held = simulation.table();
        if held.map(|t| t.table()) != expected.as_ref() {
            return inconsistent("the run's reference table is not reference.table's".to_owned());
        }
        if held.is_some_and(|t| t.cursor() + 1 >= t.table().knots().len()) {
            return inconsistent(
                "the reference table's cursor is past its last segment".to_owned(),
            );
        }
    }
    if !state.communication_time.is_finite() || !state.start_time.is_finite() {
        return inconsistent("the time is not finite".to_owned());
    }
    // Only a StepComplete state can step: its run must stand within one step before the
    // communication time, or fmi2DoStep would have to make up the difference.
    if let (MachineState::StepComplete, Some(simulation)) = (state.machine, &state.simulation) {
        let dt = simulation.params().step_size;
        let tolerance = 1e-6 * dt + 1e-12 * state.communication_time.abs();
        let lag = state.communication_time - simulation.time();
        if !(-tolerance..dt + tolerance).contains(&lag) {
            return inconsistent(format!(
                "the run stands at t = {} but the communication time is {}",
                simulation.time(),
                state.communication_time
            ));
        }
    }
    Ok(())
}
