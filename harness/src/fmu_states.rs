//! FMU states from the host side, one copy for both FMI versions: their get, set, free,
//! size, serialise and deserialise functions take the same arguments (but for the byte type
//! of the serialised state), so a table of C function pointers per version drives them.
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void};
use std::ptr::null_mut;

use wmr_tracking::fmi2::ffi as fmi2;
use wmr_tracking::fmi3::ffi as fmi3;

type Instance = *mut c_void;
type Handle = *mut c_void;

/// The serialise and deserialise functions, whose byte type differs.
#[derive(Clone, Copy)]
enum Bytes {
    Fmi2 {
        serialize: unsafe extern "C" fn(Instance, Handle, *mut c_char, usize) -> c_int,
        deserialize: unsafe extern "C" fn(Instance, *const c_char, usize, *mut Handle) -> c_int,
    },
    Fmi3 {
        serialize: unsafe extern "C" fn(Instance, Handle, *mut u8, usize) -> c_int,
        deserialize: unsafe extern "C" fn(Instance, *const u8, usize, *mut Handle) -> c_int,
    },
}

/// One version's FMU-state functions.
pub(crate) struct StateFunctions {
    get: unsafe extern "C" fn(Instance, *mut Handle) -> c_int,
    set: unsafe extern "C" fn(Instance, Handle) -> c_int,
    free: unsafe extern "C" fn(Instance, *mut Handle) -> c_int,
    size: unsafe extern "C" fn(Instance, Handle, *mut usize) -> c_int,
    bytes: Bytes,
}

pub(crate) static FMI2: StateFunctions = StateFunctions {
    get: fmi2::fmi2GetFMUstate,
    set: fmi2::fmi2SetFMUstate,
    free: fmi2::fmi2FreeFMUstate,
    size: fmi2::fmi2SerializedFMUstateSize,
    bytes: Bytes::Fmi2 {
        serialize: fmi2::fmi2SerializeFMUstate,
        deserialize: fmi2::fmi2DeSerializeFMUstate,
    },
};

pub(crate) static FMI3: StateFunctions = StateFunctions {
    get: fmi3::fmi3GetFMUState,
    set: fmi3::fmi3SetFMUState,
    free: fmi3::fmi3FreeFMUState,
    size: fmi3::fmi3SerializedFMUStateSize,
    bytes: Bytes::Fmi3 {
        serialize: fmi3::fmi3SerializeFMUState,
        deserialize: fmi3::fmi3DeserializeFMUState,
    },
};

fn handle(raw: Handle) -> Option<usize> {
    (!raw.is_null()).then_some(raw as usize)
}

// SAFETY (every function): `c` is a live instance of the version of `f`; every pointer is a
// live local or the buffer passed with its length; the FMU checks the handles it is given.
impl StateFunctions {
    /// Get the FMU state, into `existing` (updated in place) or a new one.
    pub(crate) fn get(&self, c: Instance, existing: Option<usize>) -> (c_int, Option<usize>) {
        let mut raw = existing.map_or(null_mut(), |s| s as Handle);
        let status = unsafe { (self.get)(c, &mut raw) };
        (status, handle(raw))
    }

    /// Set the FMU state.
    pub(crate) fn set(&self, c: Instance, state: usize) -> c_int {
        unsafe { (self.set)(c, state as Handle) }
    }

    /// Free the FMU state.
    pub(crate) fn free(&self, c: Instance, state: usize) -> c_int {
        let mut raw = state as Handle;
        unsafe { (self.free)(c, &mut raw) }
    }

    /// Free with a NULL pointer to the state (ignored, by both standards).
    pub(crate) fn free_null_pointer(&self, c: Instance) -> c_int {
        unsafe { (self.free)(c, null_mut()) }
    }

    /// The serialised size, then the bytes in a buffer of that size.
    pub(crate) fn serialize(&self, c: Instance, state: usize) -> (c_int, Vec<u8>) {
        let mut size = 0usize;
        let status = unsafe { (self.size)(c, state as Handle, &mut size) };
        if status != 0 {
            return (status, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        (self.serialize_into(c, state, &mut bytes), bytes)
    }

    /// Serialise into a buffer of a chosen size.
    pub(crate) fn serialize_into(&self, c: Instance, state: usize, buffer: &mut [u8]) -> c_int {
        let (state, n) = (state as Handle, buffer.len());
        match self.bytes {
            Bytes::Fmi2 { serialize, .. } => unsafe {
                serialize(c, state, buffer.as_mut_ptr().cast(), n)
            },
            Bytes::Fmi3 { serialize, .. } => unsafe { serialize(c, state, buffer.as_mut_ptr(), n) },
        }
    }

    /// Deserialise into `existing` (updated in place) or a new state.
    pub(crate) fn deserialize(
        &self,
        c: Instance,
        bytes: &[u8],
        existing: Option<usize>,
    ) -> (c_int, Option<usize>) {
        let mut raw = existing.map_or(null_mut(), |s| s as Handle);
        let status = match self.bytes {
            Bytes::Fmi2 { deserialize, .. } => unsafe {
                deserialize(c, bytes.as_ptr().cast(), bytes.len(), &mut raw)
            },
            Bytes::Fmi3 { deserialize, .. } => unsafe {
                deserialize(c, bytes.as_ptr(), bytes.len(), &mut raw)
            },
        };
        (status, handle(raw))
    }
}

/// The FMU-state methods of a host's instance, for `STATES` (this version's
/// [`StateFunctions`]) and `status` (its status reader) in the calling module.
macro_rules! fmu_state_methods {
    () => {
        /// Get the FMU state; `existing` updates a state in place.
        pub fn get_state(&self, existing: Option<State>) -> (Status, Option<State>) {
            let (raw, state) = STATES.get(self.c, existing.map(|s| s.0));
            (status(raw), state.map(State))
        }

        /// Free the FMU state through a NULL pointer to it (ignored, by the standards).
        pub fn free_state_null_pointer(&self) -> Status {
            status(STATES.free_null_pointer(self.c))
        }

        /// Set the FMU state.
        pub fn set_state(&self, state: State) -> Status {
            status(STATES.set(self.c, state.0))
        }

        /// Free the FMU state.
        pub fn free_state(&self, state: State) -> Status {
            status(STATES.free(self.c, state.0))
        }

        /// The serialised size, then the serialised state.
        pub fn serialize(&self, state: State) -> (Status, Vec<u8>) {
            let (raw, bytes) = STATES.serialize(self.c, state.0);
            (status(raw), bytes)
        }

        /// Serialise into a buffer of a chosen size.
        pub fn serialize_into(&self, state: State, buffer: &mut [u8]) -> Status {
            status(STATES.serialize_into(self.c, state.0, buffer))
        }

        /// Deserialise into a new state.
        pub fn deserialize(&self, bytes: &[u8]) -> (Status, Option<State>) {
            let (raw, state) = STATES.deserialize(self.c, bytes, None);
            (status(raw), state.map(State))
        }

        /// Deserialise into an existing state (updated in place on success).
        pub fn deserialize_into(&self, bytes: &[u8], existing: State) -> (Status, Option<State>) {
            let (raw, state) = STATES.deserialize(self.c, bytes, Some(existing.0));
            (status(raw), state.map(State))
        }
    };
}
pub(crate) use fmu_state_methods;
