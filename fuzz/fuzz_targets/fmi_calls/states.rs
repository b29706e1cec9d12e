//! The FMU-state calls of both versions, with the same oracles: get, set, free, serialise
//! (with wrong sizes and NULL buffers) and deserialise (intact, truncated, extended,
//! corrupted, forged and relabelled bytes), handles and bytes offered across instances, FMUs
//! and FMI versions (an FMI 2.0 state into an FMI 3.0 instance and the other way round must
//! be refused), and the checked round trip through fresh instances.

use std::ffi::{c_int, c_void, CString};
use std::ptr::{null, null_mut};

use wmr_fmi_harness::Harness;
use wmr_tracking::core::{FmiVersion, Interface};
use wmr_tracking::fmi2::ffi as ffi2;
use wmr_tracking::fmi2::variables::Fmu;
use wmr_tracking::fmi3::ffi as ffi3;

use super::{
    check, Blob, Fuzz, Meta, Saved, CRC_AT, ERROR, GUID_AT, HEADER_LEN, LENGTH_AT, OK, POOL, SLOTS,
};

/// An instance or FMU-state handle of either version (both are `void*`).
pub(super) type Handle = *mut c_void;

/// The C names of one version's state functions, for messages and traces.
pub(super) struct Names {
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
    pub outputs: &'static str,
}

const NAMES2: Names = Names {
    get: "fmi2GetFMUstate",
    set: "fmi2SetFMUstate",
    free: "fmi2FreeFMUstate",
    size: "fmi2SerializedFMUstateSize",
    serialize: "fmi2SerializeFMUstate",
    deserialize: "fmi2DeSerializeFMUstate",
    outputs: "fmi2Get* (outputs)",
};

const NAMES3: Names = Names {
    get: "fmi3GetFMUState",
    set: "fmi3SetFMUState",
    free: "fmi3FreeFMUState",
    size: "fmi3SerializedFMUStateSize",
    serialize: "fmi3SerializeFMUState",
    deserialize: "fmi3DeserializeFMUState",
    outputs: "fmi3Get* (outputs)",
};

/// One version's state functions (the same calls, other C names and byte types).
///
/// # Safety (every method)
/// The FMI contract: a live or NULL instance of this version, arrays of the lengths given.
#[derive(Clone, Copy, Debug)]
pub(super) struct Api(pub FmiVersion);

impl Api {
    pub fn names(self) -> &'static Names {
        match self.0 {
            FmiVersion::Fmi2 => &NAMES2,
            FmiVersion::Fmi3 => &NAMES3,
        }
    }

    pub unsafe fn get(self, c: Handle, state: *mut Handle) -> c_int {
        match self.0 {
            FmiVersion::Fmi2 => ffi2::fmi2GetFMUstate(c, state),
            FmiVersion::Fmi3 => ffi3::fmi3GetFMUState(c, state),
        }
    }

    pub unsafe fn set(self, c: Handle, state: Handle) -> c_int {
        match self.0 {
            FmiVersion::Fmi2 => ffi2::fmi2SetFMUstate(c, state),
            FmiVersion::Fmi3 => ffi3::fmi3SetFMUState(c, state),
        }
    }

    pub unsafe fn free(self, c: Handle, state: *mut Handle) -> c_int {
        match self.0 {
            FmiVersion::Fmi2 => ffi2::fmi2FreeFMUstate(c, state),
            FmiVersion::Fmi3 => ffi3::fmi3FreeFMUState(c, state),
        }
    }

    pub unsafe fn size(self, c: Handle, state: Handle, size: *mut usize) -> c_int {
        match self.0 {
            FmiVersion::Fmi2 => ffi2::fmi2SerializedFMUstateSize(c, state, size),
            FmiVersion::Fmi3 => ffi3::fmi3SerializedFMUStateSize(c, state, size),
        }
    }

    pub unsafe fn serialize(self, c: Handle, state: Handle, bytes: *mut u8, size: usize) -> c_int {
        match self.0 {
            FmiVersion::Fmi2 => ffi2::fmi2SerializeFMUstate(c, state, bytes.cast(), size),
            FmiVersion::Fmi3 => ffi3::fmi3SerializeFMUState(c, state, bytes, size),
        }
    }

    pub unsafe fn deserialize(
        self,
        c: Handle,
        bytes: *const u8,
        size: usize,
        state: *mut Handle,
    ) -> c_int {
        match self.0 {
            FmiVersion::Fmi2 => ffi2::fmi2DeSerializeFMUstate(c, bytes.cast(), size, state),
            FmiVersion::Fmi3 => ffi3::fmi3DeserializeFMUState(c, bytes, size, state),
        }
    }

    /// Every output of `fmu` read from `c` (see `outputs_of`).
    pub fn outputs(self, c: Handle, fmu: Fmu) -> (c_int, Vec<u64>) {
        match self.0 {
            FmiVersion::Fmi2 => super::outputs_of(c, fmu),
            FmiVersion::Fmi3 => super::fmi3::outputs_of(c, fmu),
        }
    }

    /// A fresh instance of `fmu` for `interface` (Co-Simulation where `fmu` has no Model
    /// Exchange) with valid arguments and no logger (FMI 2.0: `silent`'s).
    pub fn fresh(self, fmu: Fmu, silent: &Harness, interface: Interface) -> Handle {
        let me = interface == Interface::ModelExchange && fmu.has_model_exchange();
        let token = CString::new(wmr_tracking::token(fmu, self.0)).expect("no NUL");
        // SAFETY: live strings and callbacks (the harness outlives every instance the
        // fuzzer makes); no logger for FMI 3.0.
        let c = unsafe {
            match self.0 {
                FmiVersion::Fmi2 => ffi2::fmi2Instantiate(
                    c"fresh".as_ptr(),
                    c_int::from(!me),
                    token.as_ptr(),
                    c"file:///nonexistent".as_ptr(),
                    silent.callbacks_ptr(),
                    0,
                    0,
                ),
                FmiVersion::Fmi3 if me => ffi3::fmi3InstantiateModelExchange(
                    c"fresh".as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    0,
                    null_mut(),
                    None,
                ),
                FmiVersion::Fmi3 => ffi3::fmi3InstantiateCoSimulation(
                    c"fresh".as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    0,
                    0,
                    0,
                    null(),
                    0,
                    null_mut(),
                    None,
                    None,
                ),
            }
        };
        assert!(!c.is_null(), "{fmu:?} instantiates through {:?}", self.0);
        c
    }

    pub unsafe fn free_instance(self, c: Handle) {
        match self.0 {
            FmiVersion::Fmi2 => ffi2::fmi2FreeInstance(c),
            FmiVersion::Fmi3 => ffi3::fmi3FreeInstance(c),
        }
    }
}

impl Fuzz<'_> {
    /// A slot for a state call, or None for a NULL instance, and the version whose functions
    /// to call: the instance's, or for NULL or an empty slot, one the input picks.
    fn pick_state(&mut self) -> (Option<usize>, Api) {
        let slot = self.pick_any();
        let version = match self.live(slot).map(|l| l.version) {
            Some(version) => version,
            None if self.input.bool() => FmiVersion::Fmi3,
            None => FmiVersion::Fmi2,
        };
        (slot, Api(version))
    }

    /// One of this instance's states, another instance's, a freed or made-up one, or NULL.
    fn handle(&mut self, slot: Option<usize>) -> (usize, Option<Saved>) {
        let choice = self.input.u8();
        let own: Vec<Saved> = self
            .live(slot)
            .map(|l| l.states.clone())
            .unwrap_or_default();
        match choice % 8 {
            0 => (0, None),
            1 => {
                // Another slot's state: foreign here.
                let other = usize::from(self.input.u8()) % SLOTS;
                let foreign = self.slots[other]
                    .as_ref()
                    .filter(|_| Some(other) != slot)
                    .and_then(|l| l.states.first())
                    .map(|s| s.handle);
                (foreign.unwrap_or(1), None)
            }
            2 => {
                let h = self.input.u64() as usize;
                let own = own.iter().find(|s| s.handle == h).copied();
                (h, own)
            }
            _ if own.is_empty() => (0, None),
            _ => {
                let s = own[usize::from(choice) % own.len()];
                (s.handle, Some(s))
            }
        }
    }

    /// What a call that writes a state gets: an existing state of the slot to update (a
    /// quarter of the time), else none, and whether the out-pointer is NULL.
    fn out_state(&mut self, slot: Option<usize>) -> (usize, Option<Saved>, bool) {
        let (existing, own) = match self.input.u8() % 4 {
            0 => self.handle(slot),
            _ => (0, None),
        };
        (existing, own, self.input.u8().is_multiple_of(16))
    }

    pub(super) fn get_state(&mut self) {
        let (slot, api) = self.pick_state();
        let c = self.component(slot);
        let (existing, own, null_out) = self.out_state(slot);
        let mut raw_state = existing as Handle;
        // SAFETY: a live or NULL component; the out-pointer is NULL or a local.
        let raw = unsafe { api.get(c, if null_out { null_mut() } else { &mut raw_state }) };
        let raw = self.done(slot, api.names().get, raw);
        let Some(live) = self.live(slot) else { return };
        if null_out {
            assert_eq!(raw, ERROR, "GetFMUState(NULL)");
            return;
        }
        if existing == 0 || own.is_some() {
            assert_eq!(raw, OK, "GetFMUState is allowed in every state but Fatal");
        }
        if raw != OK {
            return;
        }
        let handle = raw_state as usize;
        assert_ne!(handle, 0, "GetFMUState gave OK and a NULL state");
        let saved = Saved {
            handle,
            time: live.time,
            poisoned: live.poisoned,
            forged: live.forged,
        };
        live.record_state(saved, own.map(|_| existing));
    }

    pub(super) fn set_state(&mut self) {
        let (slot, api) = self.pick_state();
        let c = self.component(slot);
        let (handle, own) = self.handle(slot);
        // SAFETY: a live or NULL component; the state is only looked up, never dereferenced.
        let raw = unsafe { api.set(c, handle as Handle) };
        let raw = self.done(slot, api.names().set, raw);
        let Some(live) = self.live(slot) else { return };
        match own {
            Some(saved) => {
                assert_eq!(raw, OK, "SetFMUState of an own state");
                live.time = saved.time;
                live.poisoned = saved.poisoned;
                live.forged = saved.forged;
            }
            None => assert_eq!(raw, ERROR, "SetFMUState of a foreign or NULL state"),
        }
    }

    pub(super) fn free_state(&mut self) {
        let (slot, api) = self.pick_state();
        let c = self.component(slot);
        let (handle, own) = self.handle(slot);
        let null_pointer = self.input.u8().is_multiple_of(16);
        let mut raw_state = handle as Handle;
        // SAFETY: a live or NULL component; the pointer is NULL or a local.
        let raw = unsafe {
            api.free(
                c,
                if null_pointer {
                    null_mut()
                } else {
                    &mut raw_state
                },
            )
        };
        let raw = self.done(slot, api.names().free, raw);
        let Some(live) = self.live(slot) else { return };
        if null_pointer {
            assert_eq!(raw, OK, "FreeFMUState(NULL) is ignored");
        } else if handle == 0 {
            assert_eq!(raw, OK, "freeing a NULL state is a no-op");
        } else if own.is_some() {
            assert_eq!(raw, OK, "FreeFMUState of an own state");
            assert!(raw_state.is_null(), "a freed state's slot is set to NULL");
            live.states.retain(|s| s.handle != handle);
        } else {
            assert_eq!(raw, ERROR, "FreeFMUState of a foreign state");
        }
    }

    pub(super) fn serialize(&mut self) {
        let (slot, api) = self.pick_state();
        let c = self.component(slot);
        let (handle, own) = self.handle(slot);
        let null_size = self.input.u8().is_multiple_of(16);
        let mut size = usize::MAX;
        // SAFETY: a live or NULL component; the out-pointer is NULL or a local.
        let raw = unsafe {
            api.size(
                c,
                handle as Handle,
                if null_size { null_mut() } else { &mut size },
            )
        };
        let raw = self.done(slot, api.names().size, raw);
        if c.is_null() {
            return;
        }
        if null_size {
            assert_eq!(raw, ERROR, "SerializedFMUStateSize(NULL size)");
            return;
        }
        match own {
            Some(_) => assert_eq!(raw, OK, "the size of an own state"),
            None => assert_eq!(raw, ERROR, "the size of a foreign state"),
        }
        let exact = raw == OK;
        let size = if exact {
            size
        } else {
            usize::from(self.input.u8())
        };
        let variant = self.input.u8() % 8;
        let length = match variant {
            0 => size + 1,
            1 => size.saturating_sub(1),
            _ => size,
        };
        let mut buffer = vec![0u8; length];
        let null_buffer = variant == 2 && length > 0;
        // SAFETY: the buffer holds `length` bytes, or is NULL.
        let raw = unsafe {
            api.serialize(
                c,
                handle as Handle,
                if null_buffer {
                    null_mut()
                } else {
                    buffer.as_mut_ptr()
                },
                length,
            )
        };
        let raw = self.done(slot, api.names().serialize, raw);
        if !exact || null_buffer || length != size {
            assert_eq!(raw, ERROR, "SerializeFMUState into a wrong buffer");
            return;
        }
        assert_eq!(raw, OK, "SerializeFMUState of an own state");
        let saved = own.expect("exact size means own");
        let live = self.live(slot).expect("a live instance");
        let (fmu, interface) = (live.fmu, live.interface);
        self.keep(Blob {
            bytes: buffer,
            meta: (saved.time, saved.poisoned, saved.forged),
            fmu,
            version: api.0,
            interface,
        });
    }

    fn keep(&mut self, blob: Blob) {
        if self.pool.len() == POOL {
            self.pool.remove(0);
        }
        self.pool.push(blob);
    }

    /// Deserialises `bytes` into `slot`, as a new state or over an own one: the status, the
    /// state on success, and whether every other argument was valid.
    fn deserialize_bytes(
        &mut self,
        slot: Option<usize>,
        api: Api,
        bytes: Option<&[u8]>,
        n: usize,
        meta: Meta,
    ) -> (c_int, Option<usize>, bool) {
        let c = self.component(slot);
        let (existing, own, null_out) = self.out_state(slot);
        let mut raw_state = existing as Handle;
        // SAFETY: `bytes` holds `n` bytes or is NULL; the out-pointer is NULL or a local.
        let raw = unsafe {
            api.deserialize(
                c,
                bytes.map_or(null(), |b| b.as_ptr()),
                n,
                if null_out { null_mut() } else { &mut raw_state },
            )
        };
        let raw = self.done(slot, api.names().deserialize, raw);
        let Some(live) = self.live(slot) else {
            return (raw, None, false);
        };
        if null_out || (bytes.is_none() && n > 0) || (existing != 0 && own.is_none()) {
            assert_eq!(
                raw, ERROR,
                "DeserializeFMUState with a bad pointer or state"
            );
            return (raw, None, false);
        }
        if raw == OK {
            let handle = raw_state as usize;
            assert_ne!(handle, 0, "DeserializeFMUState gave OK and a NULL state");
            let saved = Saved {
                handle,
                time: meta.0,
                poisoned: meta.1,
                forged: meta.2,
            };
            live.record_state(saved, own.map(|_| existing));
            (raw, Some(handle), true)
        } else {
            assert_eq!(
                raw_state as usize, existing,
                "a failed deserialisation changes nothing"
            );
            (raw, None, true)
        }
    }

    pub(super) fn deserialize(&mut self) {
        let (slot, api) = self.pick_state();
        if self.pool.is_empty() || self.input.u8().is_multiple_of(8) {
            // NULL bytes, with or without a length.
            let n = usize::from(self.input.u8() % 2) * 60;
            self.deserialize_bytes(slot, api, None, n, (None, None, false));
            return;
        }
        let blob = &self.pool[usize::from(self.input.u8()) % self.pool.len()];
        let (original, meta, made_by) = (blob.bytes.clone(), blob.meta, (blob.fmu, blob.version));
        let made_for = blob.interface;
        let mut bytes = original.clone();
        // Mutations CRC-32 and the header checks always catch (a burst stays in one field).
        let detectable = match self.input.u8() % 8 {
            0 => {
                let at = usize::from(self.input.u16()) % bytes.len();
                bytes.truncate(at);
                true
            }
            1 => {
                let n = 1 + usize::from(self.input.u8() % 64);
                let extra = self.input.take(n).to_vec();
                bytes.extend(extra);
                bytes.push(0);
                true
            }
            2 | 3 => {
                let at = usize::from(self.input.u16()) % bytes.len();
                let end = match at {
                    _ if at < CRC_AT => CRC_AT,
                    _ if at < HEADER_LEN => HEADER_LEN,
                    _ => bytes.len(),
                };
                let width = (1 + usize::from(self.input.u8() % 4)).min(end - at);
                let mut pattern: Vec<u8> = self.input.take(width).to_vec();
                pattern.resize(width, 0);
                if pattern.iter().all(|b| *b == 0) {
                    pattern[0] = 1;
                }
                for (byte, p) in bytes[at..at + width].iter_mut().zip(pattern) {
                    *byte ^= p;
                }
                true
            }
            4 => {
                // Several scattered changes: may (with odds 2^-32) collide.
                for _ in 0..1 + self.input.u8() % 8 {
                    let at = usize::from(self.input.u16()) % bytes.len();
                    bytes[at] = self.input.u8();
                }
                false
            }
            _ => false, // unmodified
        };
        let changed = bytes != original;
        let (raw, handle, clean) =
            self.deserialize_bytes(slot, api, Some(&bytes), bytes.len(), meta);
        if !clean {
            return;
        }
        let live = self.live(slot).expect("clean means live");
        let target = (live.fmu, live.version);
        // A state of the other interface fits where its machine state and run are both
        // interfaces' (Instantiated, Terminated; WmrPlant's run): no oracle but the others.
        let crossed = made_for != live.interface && made_by == target;
        if raw == OK {
            assert!(
                bytes[GUID_AT..GUID_AT + 38] == *wmr_tracking::token(target.0, target.1).as_bytes(),
                "{target:?} accepted a state that names another FMU's GUID or token"
            );
        }
        if !changed && made_by != target {
            assert_eq!(raw, ERROR, "{target:?} accepted a state of {made_by:?}");
        } else if !changed && crossed {
            if let Some(handle) = handle.filter(|_| raw == OK) {
                self.roundtrip(slot, api, handle, &bytes);
            }
        } else if !changed {
            let handle = handle.expect("intact bytes of a state always deserialise");
            self.roundtrip(slot, api, handle, &bytes);
        } else if detectable {
            assert_eq!(raw, ERROR, "corrupted serialized state accepted");
        } else if raw == OK {
            let crc_ok = bytes.len() >= HEADER_LEN
                && crc32fast::hash(&bytes[HEADER_LEN..]).to_le_bytes() == bytes[CRC_AT..HEADER_LEN];
            assert!(crc_ok, "bytes with a wrong checksum were accepted");
        }
    }

    /// The state `handle` of `slot`, just deserialised from `bytes`, re-serialises to them.
    fn roundtrip(&mut self, slot: Option<usize>, api: Api, handle: usize, bytes: &[u8]) {
        let c = self.component(slot);
        let mut size = 0usize;
        // SAFETY: a live component, an own state, a local out-pointer, a buffer of `size`.
        let again = unsafe {
            let raw = api.size(c, handle as Handle, &mut size);
            assert_eq!(check(api.names().size, raw), OK);
            let mut again = vec![0u8; size];
            let raw = api.serialize(c, handle as Handle, again.as_mut_ptr(), size);
            assert_eq!(check(api.names().serialize, raw), OK);
            again
        };
        assert!(
            again == bytes,
            "a deserialised state re-serialises to different bytes"
        );
    }

    /// Payload mutations with the length and CRC fixed up: the decoder and its consistency
    /// checks see states that pass the checksum.
    pub(super) fn forged(&mut self) {
        let (slot, api) = self.pick_state();
        if self.pool.is_empty() {
            return;
        }
        let blob = &self.pool[usize::from(self.input.u8()) % self.pool.len()];
        let (mut bytes, made_by) = (blob.bytes.clone(), (blob.fmu, blob.version));
        for _ in 0..1 + self.input.u8() % 4 {
            let payload = bytes.len() - HEADER_LEN;
            match self.input.u8() % 4 {
                0 if payload > 0 => {
                    let at = HEADER_LEN + usize::from(self.input.u16()) % payload;
                    bytes[at] = self.input.u8();
                }
                1 if payload > 8 => {
                    // An f64 field: overwrite eight bytes with a special value.
                    let at = HEADER_LEN + usize::from(self.input.u16()) % (payload - 7);
                    let v = self.input.real();
                    bytes[at..at + 8].copy_from_slice(&v.to_le_bytes());
                }
                2 => {
                    let n = usize::from(self.input.u8() % 16);
                    let extra = self.input.take(n).to_vec();
                    bytes.extend(extra);
                }
                _ => {
                    let keep = HEADER_LEN + usize::from(self.input.u16()) % (payload + 1);
                    bytes.truncate(keep);
                }
            }
        }
        let length = (bytes.len() - HEADER_LEN) as u32;
        bytes[LENGTH_AT..CRC_AT].copy_from_slice(&length.to_le_bytes());
        let crc = crc32fast::hash(&bytes[HEADER_LEN..]);
        bytes[CRC_AT..HEADER_LEN].copy_from_slice(&crc.to_le_bytes());
        // Now and then relabelled as a state of the target's FMU: the payload of one kind
        // under another's GUID, which the consistency checks must catch or make harmless.
        let target = self.live(slot).map(|l| (l.fmu, l.version));
        let relabelled = match target {
            Some((fmu, version)) if self.input.u8().is_multiple_of(4) => {
                let token = wmr_tracking::token(fmu, version);
                bytes[GUID_AT..GUID_AT + 38].copy_from_slice(token.as_bytes());
                true
            }
            _ => false,
        };
        let (raw, _, clean) =
            self.deserialize_bytes(slot, api, Some(&bytes), bytes.len(), (None, None, true));
        if clean && !relabelled && target != Some(made_by) {
            assert_eq!(
                raw, ERROR,
                "{target:?} accepted a forged state of {made_by:?}"
            );
        }
    }

    /// Saves the instance's state, reads every output, and restores the state's bytes into
    /// the instance and into a fresh instance of the same FMU and version: both read the same
    /// outputs, bit for bit, with the same status. A fresh instance of another FMU, or of the
    /// same FMU through the other FMI version, refuses the bytes.
    pub(super) fn checked_roundtrip(&mut self) {
        let (slot, api) = self.pick_state();
        let Some((fmu, interface)) = self.live(slot).map(|l| (l.fmu, l.interface)) else {
            return;
        };
        let c = self.component(slot);
        let other = Fmu::ALL[usize::from(self.input.u8()) % 3];
        let mut state: Handle = null_mut();
        // SAFETY: a live component and a local out-pointer.
        let raw = unsafe { api.get(c, &mut state) };
        assert_eq!(self.done(slot, api.names().get, raw), OK);
        let live = self.live(slot).expect("live");
        let saved = Saved {
            handle: state as usize,
            time: live.time,
            poisoned: live.poisoned,
            forged: live.forged,
        };
        live.states.push(saved);
        let (read, expected) = api.outputs(c, fmu);
        self.done(slot, api.names().outputs, read);
        let mut size = 0usize;
        // SAFETY: a live component, its own state, a local out-pointer, a buffer of `size`.
        let bytes = unsafe {
            let raw = api.size(c, state, &mut size);
            assert_eq!(self.done(slot, api.names().size, raw), OK);
            let mut bytes = vec![0u8; size];
            let raw = api.serialize(c, state, bytes.as_mut_ptr(), size);
            assert_eq!(self.done(slot, api.names().serialize, raw), OK);
            bytes
        };
        let other_version = Api(match api.0 {
            FmiVersion::Fmi2 => FmiVersion::Fmi3,
            FmiVersion::Fmi3 => FmiVersion::Fmi2,
        });
        for (kind, into) in [(fmu, api), (other, api), (fmu, other_version)] {
            let fresh = into.fresh(kind, self.silent, interface);
            let mut copy: Handle = null_mut();
            // SAFETY: a fresh instance, freed below; `bytes` holds `bytes.len()` bytes; a
            // local out-pointer.
            unsafe {
                let raw = into.deserialize(fresh, bytes.as_ptr(), bytes.len(), &mut copy);
                if (kind, into.0) == (fmu, api.0) {
                    assert_eq!(check(into.names().deserialize, raw), OK, "{fmu:?}");
                    assert_eq!(check(into.names().set, into.set(fresh, copy)), OK);
                    assert!(
                        into.outputs(fresh, fmu) == (read, expected.clone()),
                        "{fmu:?}: a fresh instance restored from the bytes reads other outputs"
                    );
                } else {
                    assert_eq!(
                        check(into.names().deserialize, raw),
                        ERROR,
                        "{fmu:?} ({:?}) into {kind:?} ({:?})",
                        api.0,
                        into.0
                    );
                    assert!(copy.is_null(), "a refused state is no state");
                }
                into.free_instance(fresh);
            }
        }
        // The same bytes back into this instance, then its outputs again.
        let mut copy: Handle = null_mut();
        // SAFETY: as above, on the live component.
        unsafe {
            let raw = api.deserialize(c, bytes.as_ptr(), bytes.len(), &mut copy);
            assert_eq!(self.done(slot, api.names().deserialize, raw), OK);
            let raw = api.set(c, copy);
            assert_eq!(self.done(slot, api.names().set, raw), OK);
        }
        let live = self.live(slot).expect("live");
        live.states.push(Saved {
            handle: copy as usize,
            ..saved
        });
        (live.time, live.poisoned, live.forged) = (saved.time, saved.poisoned, saved.forged);
        let again = api.outputs(c, fmu);
        self.done(slot, api.names().outputs, again.0);
        assert!(
            again == (read, expected),
            "{fmu:?}: the restored state reads other outputs"
        );
        self.keep(Blob {
            bytes,
            meta: (saved.time, saved.poisoned, saved.forged),
            fmu,
            version: api.0,
            interface,
        });
    }
}
