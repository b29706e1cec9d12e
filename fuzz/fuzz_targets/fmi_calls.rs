//! libFuzzer target `fmi_calls`: the input bytes are a program of FMI 2.0 and FMI 3.0 calls
//! against the exported C API, with up to four instances alive at once, each of either
//! version and of any of the three FMUs the library serves (WmrTracking, WmrController,
//! WmrPlant: chosen by the GUID or instantiationToken, as instantiation does): instantiation
//! with right and wrong arguments, the whole lifecycle, each kind's inputs (the controller's
//! measured state, the plant's torques), getters and setters of every type with random value
//! references, values (NaN, infinities, subnormals), lengths and NULL arrays, random
//! reference tables (valid and not) in `reference.table` of every FMU that has it, steps at random
//! points (fmi3DoStep with NULL out-parameters too), FMU states (get, set, free, serialize,
//! deserialize, with corrupted, forged and relabelled bytes, handed across instances, FMUs
//! and versions), status queries, debug logging with random categories, unsupported, Model
//! Exchange, clock and event-mode functions, and NULL instances; Model Exchange instances of
//! WmrPlant and WmrTracking of both versions beside the Co-Simulation ones, driven by the
//! Model Exchange calls of both versions through the harness's one handle for them. The FMI
//! 2.0 calls are in this file, the state calls of both versions in `fmi_calls/states.rs`, the
//! Model Exchange calls of both in `fmi_calls/model_exchange.rs`, the other FMI 3.0 calls in
//! `fmi_calls/fmi3.rs`. A call of one version never gets an instance of the other
//! (it gets NULL instead): that is outside both standards.
//!
//! Oracles (each a panic, which libFuzzer reports as a crash), for both versions unless
//! said otherwise:
//! - every status is in 0..=4; fmi2Pending never (steps are synchronous), Discard only from
//!   fmi2DoStep and fmi3DoStep (a diverging run, or a step past a table's last sample
//!   without a stop time) and from the FMI 2.0 status queries (a
//!   status this FMU cannot provide), Fatal never (this FMU returns it only after it caught
//!   a panic, i.e. after a bug);
//! - fmi2Instantiate, fmi3InstantiateCoSimulation and fmi3InstantiateModelExchange return
//!   non-NULL exactly for valid arguments (Model Exchange: of an FMU that has it), and that
//!   pointer works; the Scheduled Execution instantiation always returns NULL;
//! - a Model Exchange function on a Co-Simulation instance, or a Co-Simulation one on a
//!   Model Exchange instance, is Error; a derivative read Ok is finite;
//! - a NULL array with a non-zero length, a NULL instance or out-pointer is Error (but
//!   fmi3DoStep's out-parameters, which must all be given: any NULL is Error), and so is
//!   FMI 3.0's nValues != nValueReferences;
//! - after any Error the instance is in state Error until Reset or SetFMUState (FMI 3.0
//!   forbids the getters there too);
//! - fmi3DoStep's out-parameters: OK means no event, no early return, no termination and
//!   lastSuccessfulTime the step's end; Discard means terminateSimulation and a
//!   lastSuccessfulTime within the step;
//! - a value set through fmi3SetFloat64, fmi3SetInt64 or fmi3SetBoolean reads back the
//!   same, bit for bit, a String set through fmi2SetString or fmi3SetString byte for byte, and a refused FMI 3.0 setter stores nothing (the instance's
//!   serialised state is unchanged but for its machine state);
//! - a successful getter writes every element (a sentinel never survives), Booleans are 0/1;
//! - a value reference that is not a variable of the instance's FMU, or not of the getter's
//!   or setter's type, or an output given to a setter, is fmi2Error;
//! - a refused fmi2SetReal of inputs stores nothing (the inputs read back unchanged);
//! - every state serialises, its bytes deserialise into any instance of the same FMU and
//!   re-serialise to the same bytes, and into an instance of another FMU or of the same FMU
//!   made through the other version never (Error);
//!   a truncation, extension or single burst (<= 32 bits) in them is rejected, bytes whose
//!   checksum does not match are never accepted, nor bytes that name another FMU's GUID;
//! - a state got, serialised and restored (into the same instance, or a fresh one of the same
//!   FMU and version) gives the same outputs, bit for bit, with the same status;
//! - every message reaches the host's logger (FMI 2.0's printf-style, FMI 3.0's) in a
//!   declared category, with a status in 0..=4;
//! - AddressSanitizer and LeakSanitizer: no invalid access, no leak once all is freed.
//!
//! Only lengths that match real buffers are passed (or NULL with a length), so the FMU is
//! never blamed for the host's undefined behaviour.
//!
#![no_main]

#[path = "fmi_calls/fmi3.rs"]
mod fmi3;
#[path = "fmi_calls/model_exchange.rs"]
mod model_exchange;
#[path = "fmi_calls/states.rs"]
mod states;

use std::ffi::{c_char, c_int, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use wmr_fmi_harness::fmi3::Harness3;
use wmr_fmi_harness::Harness;
use wmr_tracking::core::{FmiVersion, Interface};
use wmr_tracking::fmi2::ffi::{self, fmi2CallbackFunctions, fmi2Component};
use wmr_tracking::fmi2::logging::CATEGORIES;
use wmr_tracking::fmi2::variables::{table, variable, Causality, Fmu, Kind, Var, VARIABLES};

const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;
const FATAL: c_int = 4;

const SLOTS: usize = 4;
/// One past the largest value reference.
const VR_END: u32 = {
    let mut end = 0;
    let mut i = 0;
    while i < VARIABLES.len() {
        if VARIABLES[i].var as u32 >= end {
            end = VARIABLES[i].var as u32 + 1;
        }
        i += 1;
    }
    end
};
/// Simulated seconds one input may request in total, so that no input runs for long.
const TIME_BUDGET: f64 = 100.0;
/// The smallest internal step size the fuzzer sets (smaller ones only slow it down).
const MIN_STEP_SIZE: f64 = 1e-3;
/// Serialised states kept for later deserialisation.
const POOL: usize = 8;
/// Layout of a serialised state (snapshot.rs): magic, version, GUID, length, CRC-32, payload.
const LENGTH_AT: usize = 4 + 4 + 38;
const CRC_AT: usize = LENGTH_AT + 4;
const HEADER_LEN: usize = CRC_AT + 4;
/// Where the GUID of the FMU that made a state stands in its bytes.
const GUID_AT: usize = 8;

/// Whether to print every call and its status (FMI_FUZZ_TRACE=1), to read a reproducer.
fn tracing() -> bool {
    static TRACE: OnceLock<bool> = OnceLock::new();
    *TRACE.get_or_init(|| std::env::var_os("FMI_FUZZ_TRACE").is_some())
}

/// The input, read front to back; zeros once it runs out.
struct Bytes<'a>(&'a [u8]);

impl<'a> Bytes<'a> {
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }

    fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    fn u64(&mut self) -> u64 {
        u64::from(self.u32()) | (u64::from(self.u32()) << 32)
    }

    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    fn take(&mut self, n: usize) -> &'a [u8] {
        let (head, rest) = self.0.split_at(n.min(self.0.len()));
        self.0 = rest;
        head
    }

    /// A Real: mostly plausible magnitudes, often a special value, sometimes any bit pattern.
    fn real(&mut self) -> f64 {
        match self.u8() % 16 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => -0.0,
            5 => f64::MAX,
            6 => f64::MIN_POSITIVE,
            7 => 5e-324,
            8 => f64::from_bits(self.u64()),
            9 => -f64::from(self.u16()) / 100.0,
            _ => f64::from(self.u16()) / 1000.0,
        }
    }

    /// A `reference.table` text: mostly a table of 2 to 17 rows over up to 650 s (3 or 5
    /// columns, any separator, sometimes a header and comments), else each kind of bad one
    /// (times not increasing, a number not finite or not a number, a wrong column count,
    /// one row, a start after 0) or random bytes. Never a NUL.
    fn table_text(&mut self) -> Vec<u8> {
        let kind = self.u8() % 16;
        if kind == 15 {
            let n = usize::from(self.u8());
            return self.take(n).iter().copied().filter(|b| *b != 0).collect();
        }
        let rows = 2 + usize::from(self.u8() % 16);
        let columns = if self.bool() { 5 } else { 3 };
        let separator = [" ", ",", "\t", ", "][usize::from(self.u8() % 4)];
        let span = 0.01 + f64::from(self.u16()) / 100.0;
        let mut text = String::new();
        if self.bool() {
            text.push_str("t,vd,wd\n# a comment\n\n");
        }
        for r in 0..rows {
            let mut t = span * r as f64 / (rows - 1) as f64;
            match kind {
                0 if r == rows - 1 => t = 0.0,
                1 => t += 1.0,
                _ => {}
            }
            let mut fields: Vec<String> = vec![
                t.to_string(),
                (f64::from(self.u8()) / 400.0).to_string(),
                ((f64::from(self.u8()) - 128.0) / 400.0).to_string(),
                ((f64::from(self.u8()) - 128.0) / 1000.0).to_string(),
                ((f64::from(self.u8()) - 128.0) / 1000.0).to_string(),
            ];
            fields.truncate(columns);
            match kind {
                2 if r == 1 => fields[1] = self.real().to_string(),
                3 if r == 1 => fields[2] = "x".to_owned(),
                4 if r == rows - 1 => {
                    fields.pop();
                }
                5 if r == 0 => fields.push("0".to_owned()),
                _ => {}
            }
            text.push_str(&fields.join(separator));
            text.push_str(if r % 3 == 2 { " # note\n" } else { "\n" });
            if kind == 6 {
                break;
            }
        }
        text.into_bytes()
    }

    /// A value reference: 0, every variable, a few past the end, or any u32.
    fn vr(&mut self) -> u32 {
        match self.u8() {
            255 => self.u32(),
            b => u32::from(b) % (VR_END + 3),
        }
    }
}

/// Checks a status against what any call may return; `Discard` only where allowed.
fn legal(function: &str, raw: c_int, may_discard: bool) -> c_int {
    assert!(
        (0..=4).contains(&raw),
        "{function} returned {raw}: not a status, or Pending (5) from a synchronous FMU"
    );
    assert_ne!(
        raw, FATAL,
        "{function} returned Fatal: the FMU caught a panic"
    );
    if !may_discard {
        assert_ne!(raw, DISCARD, "{function} returned fmi2Discard");
    }
    raw
}

fn check(function: &str, raw: c_int) -> c_int {
    legal(function, raw, false)
}

/// A call that must fail whatever the instance's state.
fn must_fail(function: &str, raw: c_int) {
    assert_eq!(check(function, raw), ERROR, "{function} must be an Error");
}

/// An FMU state the fuzzer holds, and what it knows of it.
#[derive(Clone, Copy)]
struct Saved {
    handle: usize,
    /// The communication point it holds, when known.
    time: Option<f64>,
    /// Whether it is in state Error, when known.
    poisoned: Option<bool>,
    /// Decoded from bytes with a fixed-up checksum.
    forged: bool,
}

/// Serialised bytes and what they hold.
struct Blob {
    bytes: Vec<u8>,
    meta: Meta,
    /// The FMU whose instance made them, and that instance's FMI version and interface.
    fmu: Fmu,
    version: FmiVersion,
    interface: Interface,
}

/// What the fuzzer knows of a state: (time, poisoned, forged).
type Meta = (Option<f64>, Option<bool>, bool);

/// A live instance and the fuzzer's shadow of it.
struct Live {
    c: fmi2Component,
    fmu: Fmu,
    version: FmiVersion,
    interface: Interface,
    time: Option<f64>,
    poisoned: Option<bool>,
    states: Vec<Saved>,
    /// Holds a forged state (re-sealed bytes, which may describe an impossible state).
    forged: bool,
}

impl Live {
    fn result(&mut self, raw: c_int) -> c_int {
        if raw == ERROR {
            self.poisoned = Some(true);
        }
        raw
    }

    /// Records a state the instance got or deserialised: an update in place of `existing`
    /// (whose handle it must keep), or a new one.
    fn record_state(&mut self, saved: Saved, existing: Option<usize>) {
        match existing {
            Some(existing) => {
                assert_eq!(
                    saved.handle, existing,
                    "an update in place keeps the handle"
                );
                let s = self.states.iter_mut().find(|s| s.handle == existing);
                *s.expect("own state") = saved;
            }
            None => self.states.push(saved),
        }
    }

    /// Calls that the Error state forbids must fail there.
    fn forbidden_when_poisoned(&self, function: &str, raw: c_int) {
        if self.poisoned == Some(true) {
            assert_eq!(raw, ERROR, "{function} must be an Error in state Error");
        }
    }
}

struct Fuzz<'a> {
    input: Bytes<'a>,
    logger: &'a Harness,
    silent: &'a Harness,
    /// The FMI 3.0 host whose logger the FMI 3.0 instances get (or none, as chosen).
    logger3: &'a Harness3,
    slots: [Option<Live>; SLOTS],
    pool: Vec<Blob>,
    budget: f64,
}

/// Which of the three FMUs a GUID choice names (0, 1: WmrTracking, as the seeds assume).
fn fmu_of_choice(choice: u8) -> Option<Fmu> {
    match choice % 6 {
        0 | 1 => Some(Fmu::Tracking),
        4 => Some(Fmu::Controller),
        5 => Some(Fmu::Plant),
        _ => None,
    }
}

/// Whether `vr` is a variable of `fmu` that a call of `function`'s type may access: a getter
/// reads any causality, a setter anything but an output.
fn accessible(fmu: Fmu, vr: u32, types: fn(&Kind) -> bool, setter: bool) -> bool {
    variable(vr)
        .and_then(|v| v.in_fmu(fmu))
        .is_some_and(|v| types(&v.kind) && !(setter && v.causality == Causality::Output))
}

fn real_type(kind: &Kind) -> bool {
    matches!(kind, Kind::Real { .. })
}

fn integer_type(kind: &Kind) -> bool {
    matches!(kind, Kind::Integer { .. } | Kind::Enumeration { .. })
}

fn boolean_type(kind: &Kind) -> bool {
    matches!(kind, Kind::Boolean { .. })
}

fn string_type(kind: &Kind) -> bool {
    matches!(kind, Kind::String { .. })
}

/// The value references of `fmu`'s variables of one causality and type.
fn refs(fmu: Fmu, causality: Causality, types: fn(&Kind) -> bool) -> Vec<u32> {
    table(fmu)
        .filter(|v| v.causality == causality && types(&v.kind))
        .map(|v| v.value_reference())
        .collect()
}

/// Reads every output of `fmu` from `c`: the first status that is not OK (later getters are
/// not called), or OK, and the values as bits, so that two reads compare bit for bit.
fn outputs_of(c: fmi2Component, fmu: Fmu) -> (c_int, Vec<u64>) {
    let mut bits = Vec::new();
    let reals = refs(fmu, Causality::Output, real_type);
    let mut values = vec![0.0f64; reals.len()];
    // SAFETY: a live component; both arrays hold `reals.len()` elements.
    let raw = unsafe { ffi::fmi2GetReal(c, reals.as_ptr(), reals.len(), values.as_mut_ptr()) };
    if raw != OK {
        return (raw, bits);
    }
    bits.extend(values.iter().map(|v| v.to_bits()));
    let integers = refs(fmu, Causality::Output, integer_type);
    let mut values = vec![0; integers.len()];
    // SAFETY: as above.
    let raw =
        unsafe { ffi::fmi2GetInteger(c, integers.as_ptr(), integers.len(), values.as_mut_ptr()) };
    if raw != OK {
        return (raw, bits);
    }
    bits.extend(values.iter().map(|v| *v as u64));
    let booleans = refs(fmu, Causality::Output, boolean_type);
    let mut values = vec![0; booleans.len()];
    // SAFETY: as above.
    let raw =
        unsafe { ffi::fmi2GetBoolean(c, booleans.as_ptr(), booleans.len(), values.as_mut_ptr()) };
    if raw == OK {
        bits.extend(values.iter().map(|v| *v as u64));
    }
    (raw, bits)
}

fn c_string(bytes: &[u8]) -> CString {
    CString::new(
        bytes
            .iter()
            .copied()
            .filter(|b| *b != 0)
            .collect::<Vec<u8>>(),
    )
    .expect("NULs removed")
}

impl Fuzz<'_> {
    /// A slot index for an FMI 2.0 call, or None for a NULL component (also for a slot that
    /// holds an FMI 3.0 instance).
    fn pick(&mut self) -> Option<usize> {
        self.pick_of(FmiVersion::Fmi2)
    }

    /// A slot index for a call of `version`, or None for a NULL instance (also for a slot
    /// that holds an instance of the other version).
    fn pick_of(&mut self, version: FmiVersion) -> Option<usize> {
        self.pick_any()
            .filter(|i| self.slots[*i].as_ref().is_none_or(|l| l.version == version))
    }

    /// A slot index, whatever it holds, or None for a NULL instance.
    fn pick_any(&mut self) -> Option<usize> {
        let i = usize::from(self.input.u8() % (SLOTS as u8 + 1));
        (i < SLOTS).then_some(i)
    }

    /// The component of a slot: NULL when the slot is empty or for `None`.
    fn component(&self, slot: Option<usize>) -> fmi2Component {
        slot.and_then(|i| self.slots[i].as_ref())
            .map_or(null_mut(), |l| l.c)
    }

    /// Records the result of a call on `slot`; a NULL component must give fmi2Error.
    fn done(&mut self, slot: Option<usize>, function: &str, raw: c_int) -> c_int {
        if tracing() {
            eprintln!("{function} on slot {slot:?} -> {raw}");
            if raw != OK {
                let last = match self.live(slot).map(|l| l.version) {
                    Some(FmiVersion::Fmi3) => self.logger3.records().pop(),
                    _ => self.logger.records().pop(),
                };
                if let Some(record) = last {
                    eprintln!("  last message: {}", record.message);
                }
            }
        }
        let may_discard = function == "fmi2DoStep"
            || function == "fmi3DoStep"
            || (function.starts_with("fmi2Get") && function.ends_with("Status"));
        let raw = legal(function, raw, may_discard);
        match slot.and_then(|i| self.slots[i].as_mut()) {
            Some(live) => live.result(raw),
            None => {
                assert_eq!(raw, ERROR, "{function} with a NULL component");
                raw
            }
        }
    }

    /// Whether `vrs` holds a value reference that is no variable of the slot's FMU of the
    /// call's type (or, for a setter, an output): such a call must be fmi2Error.
    fn foreign(
        &self,
        slot: Option<usize>,
        vrs: Option<&[u32]>,
        types: fn(&Kind) -> bool,
        setter: bool,
    ) -> bool {
        let fmu = slot.and_then(|i| self.slots[i].as_ref()).map(|l| l.fmu);
        match (fmu, vrs) {
            (Some(fmu), Some(vrs)) => vrs.iter().any(|vr| !accessible(fmu, *vr, types, setter)),
            _ => false,
        }
    }

    /// Whether `slot` holds a Model Exchange instance, which the calls of Co-Simulation's
    /// "never allowed" tables do not fit.
    pub(crate) fn co_simulation_only(&self, slot: Option<usize>) -> bool {
        slot.and_then(|i| self.slots[i].as_ref())
            .is_some_and(|l| l.interface == Interface::ModelExchange)
    }

    fn live(&mut self, slot: Option<usize>) -> Option<&mut Live> {
        slot.and_then(|i| self.slots[i].as_mut())
    }

    fn run(&mut self) {
        while !self.input.is_empty() {
            // Opcodes keep the meaning the seeds were written for; the state calls (15 to 19,
            // 23, 25) serve both versions, 26 and above are FMI 3.0's other calls.
            match self.input.u8() % 40 {
                0 => self.instantiate(),
                1 => self.free_instance(),
                2 => self.setup_experiment(),
                3..=5 => self.lifecycle(),
                6 => self.get_real(),
                7 => self.set_real(),
                8 => self.get_integer(),
                9 => self.set_integer(),
                10 => self.get_boolean(),
                11 => self.set_boolean(),
                12 => self.strings(),
                13 | 14 => self.do_step(),
                15 => self.get_state(),
                16 => self.set_state(),
                17 => self.free_state(),
                18 => self.serialize(),
                19 => self.deserialize(),
                20 => self.status_query(),
                21 => self.debug_logging(),
                22 => self.unsupported(),
                23 => self.forged(),
                24 if self.input.bool() => self.kind_inputs(),
                24 => self.model_exchange(),
                25 => self.checked_roundtrip(),
                26 => self.instantiate3(),
                27 => self.enter_initialization_mode3(),
                28 => self.lifecycle3(),
                29 | 30 => self.do_step3(),
                31 => self.get_float64(),
                32 => self.set_float64(),
                33 => self.int32(),
                34 => self.int64(),
                35 => self.boolean3(),
                36 => self.absent_types3(),
                37 => self.unsupported3(),
                38 => self.debug_logging3(),
                _ => self.inputs3(),
            }
        }
        for i in 0..SLOTS {
            self.free_slot(i);
        }
        let records = self.logger.records();
        for record in records.iter().chain(&self.logger3.records()) {
            assert!(
                CATEGORIES.contains(&record.category.as_str()),
                "a message in undeclared category {record:?}"
            );
            assert!((0..=4).contains(&record.status), "{record:?}");
        }
    }

    fn free_slot(&mut self, i: usize) {
        if let Some(live) = self.slots[i].take() {
            // SAFETY: a live instance this target got from its version's instantiation,
            // freed once, by that version's function.
            unsafe { states::Api(live.version).free_instance(live.c) };
        }
    }

    fn instantiate(&mut self) {
        let slot = usize::from(self.input.u8()) % SLOTS;
        self.free_slot(slot);
        let name: Option<CString> = match self.input.u8() % 6 {
            0 => Some(c_string(b"robot")),
            1 => Some(c_string("robot %n%s%x 100% ünïcødé".as_bytes())),
            2 => Some(c_string(b"")),
            3 => None,
            4 => {
                let n = usize::from(self.input.u8() % 24);
                Some(c_string(self.input.take(n)))
            }
            _ => Some(c_string(&[b'%'; 300])),
        };
        let fmu_type = match self.input.u8() % 4 {
            0 | 1 => 1,
            2 => 0,
            _ => self.input.u32() as c_int,
        };
        let guid_choice = self.input.u8();
        let fmu = fmu_of_choice(guid_choice);
        let guid: Option<CString> = match (fmu, guid_choice % 6) {
            (Some(fmu), _) => Some(c_string(wmr_tracking::guid(fmu).as_bytes())),
            (None, 2) => Some(c_string(b"{00000000-0000-0000-0000-000000000000}%s")),
            _ => None,
        };
        let callbacks: *const fmi2CallbackFunctions = match self.input.u8() % 3 {
            0 => self.logger.callbacks_ptr(),
            1 => self.silent.callbacks_ptr(),
            _ => null(),
        };
        let logging_on = c_int::from(self.input.bool());
        let interface = match fmu_type {
            0 => Some(Interface::ModelExchange),
            1 => Some(Interface::CoSimulation),
            _ => None,
        };
        let valid = name.as_ref().is_some_and(|n| !n.as_bytes().is_empty())
            && fmu.is_some_and(|fmu| fmu_type == 1 || fmu.has_model_exchange())
            && interface.is_some()
            && !callbacks.is_null();
        // SAFETY: every pointer is NULL or a live NUL-terminated string / callbacks struct
        // that outlives the instance (the harnesses outlive every slot).
        let c = unsafe {
            if tracing() {
                eprintln!("fmi2Instantiate({name:?}, {fmu_type}, {guid:?}) into slot {slot}");
            }
            ffi::fmi2Instantiate(
                name.as_ref().map_or(null(), |n| n.as_ptr()),
                fmu_type,
                guid.as_ref().map_or(null(), |g| g.as_ptr()),
                c"file:///nonexistent".as_ptr(),
                callbacks,
                0,
                logging_on,
            )
        };
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi2Instantiate returned {c:?} for name {name:?}, type {fmu_type}, GUID {guid:?}, \
             callbacks {callbacks:?}"
        );
        if c.is_null() {
            return;
        }
        // A usable instance: an empty fmi2SetReal is allowed right after instantiation.
        // SAFETY: a fresh component; NULL arrays with length 0.
        let raw = unsafe { ffi::fmi2SetReal(c, null(), 0, null()) };
        assert_eq!(check("fmi2SetReal", raw), OK, "a fresh instance works");
        self.slots[slot] = Some(Live {
            c,
            fmu: fmu.expect("valid"),
            version: FmiVersion::Fmi2,
            interface: interface.expect("valid"),
            time: Some(0.0),
            poisoned: Some(false),
            states: Vec::new(),
            forged: false,
        });
    }

    fn free_instance(&mut self) {
        match self.pick_any() {
            Some(i) => self.free_slot(i),
            // SAFETY: NULL is a no-op by contract, in both versions.
            None => unsafe {
                ffi::fmi2FreeInstance(null_mut());
                wmr_tracking::fmi3::ffi::fmi3FreeInstance(null_mut());
            },
        }
    }

    fn setup_experiment(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let tolerance_defined = c_int::from(self.input.bool());
        let tolerance = self.input.real();
        #[allow(unused_mut)]
        let start = self.input.real();
        let stop_defined = self.input.bool();
        let stop = match self.input.u8() % 3 {
            0 => self.input.real(),
            _ => start + f64::from(self.input.u16()) / 100.0,
        };
        // SAFETY: a live or NULL component; no pointers.
        let raw = unsafe {
            ffi::fmi2SetupExperiment(
                c,
                tolerance_defined,
                tolerance,
                start,
                c_int::from(stop_defined),
                stop,
            )
        };
        let raw = self.done(slot, "fmi2SetupExperiment", raw);
        if let Some(live) = self.live(slot) {
            live.forbidden_when_poisoned("fmi2SetupExperiment", raw);
            if raw == OK {
                live.time = Some(start);
            }
        }
    }

    fn lifecycle(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let which = self.input.u8() % 4;
        // SAFETY: a live or NULL component; no pointers.
        let (function, raw) = unsafe {
            match which {
                0 => (
                    "fmi2EnterInitializationMode",
                    ffi::fmi2EnterInitializationMode(c),
                ),
                1 => (
                    "fmi2ExitInitializationMode",
                    ffi::fmi2ExitInitializationMode(c),
                ),
                2 => ("fmi2Terminate", ffi::fmi2Terminate(c)),
                _ => ("fmi2Reset", ffi::fmi2Reset(c)),
            }
        };
        let raw = self.done(slot, function, raw);
        if let Some(live) = self.live(slot) {
            if which == 3 {
                assert_eq!(raw, OK, "fmi2Reset is allowed in every state but Fatal");
                live.poisoned = Some(false);
                live.forged = false;
                live.time = Some(0.0);
            } else {
                live.forbidden_when_poisoned(function, raw);
            }
        }
    }

    /// A value-reference array of a random length, or NULL (possibly with a length).
    fn vrs(&mut self) -> (Option<Vec<u32>>, usize) {
        let n = usize::from(self.input.u8() % 6);
        let vrs: Vec<u32> = (0..n).map(|_| self.input.vr()).collect();
        match self.input.u8() % 8 {
            0 => (None, n),
            1 => (None, 0),
            _ => (Some(vrs), n),
        }
    }

    /// NULL or the array; a NULL with a non-zero length must fail.
    fn null_with_length(&self, arrays: &[bool], n: usize) -> bool {
        n > 0 && arrays.iter().any(|present| !present)
    }

    fn get_real(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let (vrs, n) = self.vrs();
        let with_values = !self.input.is_empty() && !self.input.u8().is_multiple_of(8);
        const SENTINEL: u64 = 0x7ff4_dead_beef_0001;
        let mut values = vec![f64::from_bits(SENTINEL); n];
        // SAFETY: every non-NULL array holds `n` elements.
        let raw = unsafe {
            ffi::fmi2GetReal(
                c,
                vrs.as_ref().map_or(null(), |v| v.as_ptr()),
                n,
                if with_values {
                    values.as_mut_ptr()
                } else {
                    null_mut()
                },
            )
        };
        let raw = self.done(slot, "fmi2GetReal", raw);
        if self.foreign(slot, vrs.as_deref(), real_type, false) {
            assert_eq!(
                raw, ERROR,
                "fmi2GetReal of a value reference not accessible in this FMU"
            );
        }
        if self.null_with_length(&[vrs.is_some(), with_values], n) {
            assert_eq!(raw, ERROR, "fmi2GetReal with a NULL array of length {n}");
        }
        if raw == OK && with_values {
            assert!(
                values.iter().all(|v| v.to_bits() != SENTINEL),
                "fmi2GetReal returned OK without writing every value"
            );
        }
    }

    fn set_real(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let (vrs, n) = self.vrs();
        let with_values = !self.input.u8().is_multiple_of(8);
        let mut values: Vec<f64> = (0..n).map(|_| self.input.real()).collect();
        // Tiny internal steps only make the fuzzer slow (many steps per call).
        if let Some(vrs) = &vrs {
            for (vr, value) in vrs.iter().zip(values.iter_mut()) {
                if *vr == Var::StepSize as u32 && *value > 0.0 && *value < MIN_STEP_SIZE {
                    *value = MIN_STEP_SIZE;
                }
            }
        }
        // SAFETY: every non-NULL array holds `n` elements.
        let raw = unsafe {
            ffi::fmi2SetReal(
                c,
                vrs.as_ref().map_or(null(), |v| v.as_ptr()),
                n,
                if with_values { values.as_ptr() } else { null() },
            )
        };
        if tracing() {
            eprintln!("fmi2SetReal({vrs:?}, {values:?})");
        }
        let raw = self.done(slot, "fmi2SetReal", raw);
        if self.foreign(slot, vrs.as_deref(), real_type, true) {
            assert_eq!(
                raw, ERROR,
                "fmi2SetReal of a value reference not accessible in this FMU"
            );
        }
        if self.null_with_length(&[vrs.is_some(), with_values], n) {
            assert_eq!(raw, ERROR, "fmi2SetReal with a NULL array of length {n}");
        }
        if values.iter().any(|v| !v.is_finite()) {
            assert_eq!(raw, ERROR, "fmi2SetReal of a non-finite value");
        }
        if let Some(live) = self.live(slot) {
            live.forbidden_when_poisoned("fmi2SetReal", raw);
        }
    }

    fn get_integer(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let (vrs, n) = self.vrs();
        let with_values = !self.input.u8().is_multiple_of(8);
        const SENTINEL: i32 = i32::MIN + 7;
        let mut values = vec![SENTINEL; n];
        // SAFETY: every non-NULL array holds `n` elements.
        let raw = unsafe {
            ffi::fmi2GetInteger(
                c,
                vrs.as_ref().map_or(null(), |v| v.as_ptr()),
                n,
                if with_values {
                    values.as_mut_ptr()
                } else {
                    null_mut()
                },
            )
        };
        let raw = self.done(slot, "fmi2GetInteger", raw);
        if self.foreign(slot, vrs.as_deref(), integer_type, false) {
            assert_eq!(
                raw, ERROR,
                "fmi2GetInteger of a value reference not accessible in this FMU"
            );
        }
        if self.null_with_length(&[vrs.is_some(), with_values], n) {
            assert_eq!(raw, ERROR, "fmi2GetInteger with a NULL array of length {n}");
        }
        if raw == OK && with_values {
            assert!(values.iter().all(|v| *v != SENTINEL), "unwritten Integer");
        }
    }

    fn set_integer(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let (vrs, n) = self.vrs();
        let with_values = !self.input.u8().is_multiple_of(8);
        let values: Vec<i32> = (0..n)
            .map(|_| match self.input.u8() % 4 {
                0 => self.input.u32() as i32,
                _ => i32::from(self.input.u8() % 5),
            })
            .collect();
        // SAFETY: every non-NULL array holds `n` elements.
        let raw = unsafe {
            ffi::fmi2SetInteger(
                c,
                vrs.as_ref().map_or(null(), |v| v.as_ptr()),
                n,
                if with_values { values.as_ptr() } else { null() },
            )
        };
        let raw = self.done(slot, "fmi2SetInteger", raw);
        if self.foreign(slot, vrs.as_deref(), integer_type, true) {
            assert_eq!(
                raw, ERROR,
                "fmi2SetInteger of a value reference not accessible in this FMU"
            );
        }
        if self.null_with_length(&[vrs.is_some(), with_values], n) {
            assert_eq!(raw, ERROR, "fmi2SetInteger with a NULL array of length {n}");
        }
        if let Some(live) = self.live(slot) {
            live.forbidden_when_poisoned("fmi2SetInteger", raw);
        }
    }

    fn get_boolean(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let (vrs, n) = self.vrs();
        let with_values = !self.input.u8().is_multiple_of(8);
        let mut values = vec![-7; n];
        // SAFETY: every non-NULL array holds `n` elements.
        let raw = unsafe {
            ffi::fmi2GetBoolean(
                c,
                vrs.as_ref().map_or(null(), |v| v.as_ptr()),
                n,
                if with_values {
                    values.as_mut_ptr()
                } else {
                    null_mut()
                },
            )
        };
        let raw = self.done(slot, "fmi2GetBoolean", raw);
        if self.foreign(slot, vrs.as_deref(), boolean_type, false) {
            assert_eq!(
                raw, ERROR,
                "fmi2GetBoolean of a value reference not accessible in this FMU"
            );
        }
        if self.null_with_length(&[vrs.is_some(), with_values], n) {
            assert_eq!(raw, ERROR, "fmi2GetBoolean with a NULL array of length {n}");
        }
        if raw == OK && with_values {
            assert!(
                values.iter().all(|v| *v == 0 || *v == 1),
                "fmi2GetBoolean wrote {values:?}: not fmi2False/fmi2True"
            );
        }
    }

    fn set_boolean(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let (vrs, n) = self.vrs();
        let with_values = !self.input.u8().is_multiple_of(8);
        let values: Vec<c_int> = (0..n).map(|_| c_int::from(self.input.u8()) - 1).collect();
        // SAFETY: every non-NULL array holds `n` elements.
        let raw = unsafe {
            ffi::fmi2SetBoolean(
                c,
                vrs.as_ref().map_or(null(), |v| v.as_ptr()),
                n,
                if with_values { values.as_ptr() } else { null() },
            )
        };
        let raw = self.done(slot, "fmi2SetBoolean", raw);
        if self.foreign(slot, vrs.as_deref(), boolean_type, true) {
            assert_eq!(
                raw, ERROR,
                "fmi2SetBoolean of a value reference not accessible in this FMU"
            );
        }
        if self.null_with_length(&[vrs.is_some(), with_values], n) {
            assert_eq!(raw, ERROR, "fmi2SetBoolean with a NULL array of length {n}");
        }
        if let Some(live) = self.live(slot) {
            live.forbidden_when_poisoned("fmi2SetBoolean", raw);
        }
    }

    /// fmi2GetString / fmi2SetString: there are no String variables, so any non-empty call fails.
    /// fmi2GetString and fmi2SetString, mostly of `reference.table` with a random table
    /// (valid or not), then often `reference.source = table`; a slot of FMI 3.0 gets the
    /// FMI 3.0 calls. A value set reads back the same bytes wherever a getter may read.
    fn strings(&mut self) {
        let slot = self.pick_any();
        if self
            .live(slot)
            .is_some_and(|l| l.version == FmiVersion::Fmi3)
        {
            return self.strings3(slot);
        }
        let c = self.component(slot);
        let (vrs, n) = match self.input.u8() % 4 {
            0 => self.vrs(),
            _ => (Some(vec![Var::ReferenceTable as u32]), 1),
        };
        let with_values = !self.input.u8().is_multiple_of(8);
        let set = self.input.bool();
        let vr_ptr = vrs.as_ref().map_or(null(), |v| v.as_ptr());
        let bad_arrays = self.null_with_length(&[vrs.is_some(), with_values], n);
        if set {
            let texts: Vec<CString> = (0..n).map(|_| c_string(&self.input.table_text())).collect();
            let pointers: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
            let v = if with_values {
                pointers.as_ptr()
            } else {
                null()
            };
            let foreign = self.foreign(slot, vrs.as_deref(), string_type, true);
            // SAFETY: every non-NULL array holds `n` elements, every string is NUL-terminated.
            let raw = unsafe { ffi::fmi2SetString(c, vr_ptr, n, v) };
            let raw = self.done(slot, "fmi2SetString", raw);
            if foreign || bad_arrays {
                assert_eq!(raw, ERROR, "fmi2SetString of {vrs:?} must be an Error");
            }
            if raw == OK && n == 1 {
                // Read back when the input asks (a getter is an Error in Instantiated).
                let read_back = self.input.bool();
                let mut out = [null::<c_char>()];
                // SAFETY: one value reference and a one-element out-array.
                let raw = read_back
                    .then(|| unsafe { ffi::fmi2GetString(c, vr_ptr, 1, out.as_mut_ptr()) });
                if raw.is_some_and(|raw| self.done(slot, "fmi2GetString", raw) == OK) {
                    // SAFETY: an Ok getter's pointer, valid until the next call.
                    let back = unsafe { CStr::from_ptr(out[0]) };
                    assert_eq!(back.to_bytes(), texts[0].as_bytes(), "a String reads back");
                }
                if self.input.bool() {
                    let source = [Var::ReferenceSource as u32];
                    // SAFETY: one value reference and one value.
                    let raw = unsafe { ffi::fmi2SetInteger(c, source.as_ptr(), 1, [3].as_ptr()) };
                    self.done(slot, "fmi2SetInteger", raw);
                }
            }
        } else {
            let mut values: Vec<*const c_char> = vec![null(); n];
            let v = if with_values {
                values.as_mut_ptr()
            } else {
                null_mut()
            };
            let foreign = self.foreign(slot, vrs.as_deref(), string_type, false);
            // SAFETY: every non-NULL array holds `n` elements.
            let raw = unsafe { ffi::fmi2GetString(c, vr_ptr, n, v) };
            let raw = self.done(slot, "fmi2GetString", raw);
            if foreign || bad_arrays {
                assert_eq!(raw, ERROR, "fmi2GetString of {vrs:?} must be an Error");
            }
            if raw == OK {
                assert!(
                    values.iter().all(|p| !p.is_null()),
                    "a successful fmi2GetString writes every element"
                );
            }
        }
    }

    fn do_step(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let mut known = self.live(slot).and_then(|l| l.time);
        // A forged or restored state of unknown time: ask for it (this may fail, and then
        // the step fails too, as the instance cannot be in StepComplete).
        if known.is_none() && !c.is_null() && self.input.bool() {
            let mut t = f64::NAN;
            // SAFETY: a live component and a writable out-pointer.
            let raw = unsafe { ffi::fmi2GetRealStatus(c, 2, &mut t) };
            if self.done(slot, "fmi2GetRealStatus", raw) == OK {
                known = Some(t);
            }
        }
        let now = known.unwrap_or(0.0);
        let current = match self.input.u8() % 8 {
            0 => self.input.real(),
            1 => now + 1e-12,
            _ => now,
        };
        let mut h = match self.input.u8() % 8 {
            0 => self.input.real(),
            1 => 0.1,
            2 => 1.0,
            3 => f64::from(self.input.u16()) / 1000.0,
            4 => -0.01,
            _ => 0.01,
        };
        if h.is_finite() && h > 0.0 {
            h = h.min(self.budget.max(MIN_STEP_SIZE));
            self.budget -= h;
        }
        let stop_marker = self.input.bool();
        // SAFETY: a live or NULL component; no pointers.
        let raw = unsafe { ffi::fmi2DoStep(c, current, h, c_int::from(stop_marker)) };
        let raw = self.done(slot, "fmi2DoStep", raw);
        if let Some(live) = self.live(slot) {
            live.forbidden_when_poisoned("fmi2DoStep", raw);
            if raw == OK {
                live.time = Some(current + h);
            }
        }
        if !h.is_finite() || h <= 0.0 || !current.is_finite() {
            assert_eq!(raw, ERROR, "fmi2DoStep({current}, {h})");
        }
    }

    /// fmi2SetReal of some of the instance's own inputs (WmrController's measured state and
    /// `input.*`, WmrPlant's torques, WmrTracking's `input.*`), mostly plausible values, some
    /// beyond the limits or special. A refused call must store nothing.
    fn kind_inputs(&mut self) {
        let slot = self.pick();
        let Some(fmu) = self.live(slot).map(|l| l.fmu) else {
            return;
        };
        let c = self.component(slot);
        let inputs = refs(fmu, Causality::Input, real_type);
        let mask = self.input.u8() | 1;
        let chosen: Vec<u32> = inputs
            .iter()
            .enumerate()
            .filter(|(k, _)| mask & (1 << (k % 8)) != 0)
            .map(|(_, vr)| *vr)
            .collect();
        let values: Vec<f64> = chosen
            .iter()
            .map(|_| match self.input.u8() % 4 {
                // Around the scenarios' poses, speeds and torques, now and then past
                // limits.v_cm1 (1.5 m/s) or limits.tau_max.
                0 | 1 => (f64::from(self.input.u16()) / 32768.0 - 1.0) * 2.0,
                2 => (f64::from(self.input.u16()) / 32768.0 - 1.0) * 200.0,
                _ => self.input.real(),
            })
            .collect();
        // Reading the inputs first (forbidden before initialisation) only when asked to.
        let verify = self.input.bool();
        let mut before = vec![f64::NAN; inputs.len()];
        // SAFETY: a live component; the arrays hold `inputs.len()` / `chosen.len()` elements.
        let (read, raw) = unsafe {
            let read = if verify {
                let read = ffi::fmi2GetReal(c, inputs.as_ptr(), inputs.len(), before.as_mut_ptr());
                self.done(slot, "fmi2GetReal", read)
            } else {
                ERROR
            };
            let raw = ffi::fmi2SetReal(c, chosen.as_ptr(), chosen.len(), values.as_ptr());
            (read, self.done(slot, "fmi2SetReal", raw))
        };
        if values.iter().any(|v| !v.is_finite()) {
            assert_eq!(raw, ERROR, "fmi2SetReal of a non-finite input");
        }
        if let Some(live) = self.live(slot) {
            live.forbidden_when_poisoned("fmi2SetReal", raw);
        }
        if read == OK && raw == ERROR {
            let mut after = vec![f64::NAN; inputs.len()];
            // SAFETY: as above.
            let again =
                unsafe { ffi::fmi2GetReal(c, inputs.as_ptr(), inputs.len(), after.as_mut_ptr()) };
            let again = self.done(slot, "fmi2GetReal", again);
            assert_eq!(again, OK, "the inputs are readable in state Error");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
            assert_eq!(
                bits(&after),
                bits(&before),
                "{fmu:?}: a refused fmi2SetReal stored inputs"
            );
        }
    }

    fn status_query(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let kind = match self.input.u8() % 8 {
            7 => self.input.u32() as c_int,
            k => c_int::from(k) - 1,
        };
        let null_value = self.input.u8().is_multiple_of(8);
        let which = self.input.u8() % 5;
        let (mut status, mut real, mut integer, mut boolean) = (-7, f64::NAN, -7, -7);
        let mut string: *const c_char = null();
        // SAFETY: a live or NULL component; every out-pointer is NULL or a local.
        let (function, raw) = unsafe {
            match which {
                0 => (
                    "fmi2GetStatus",
                    ffi::fmi2GetStatus(c, kind, if null_value { null_mut() } else { &mut status }),
                ),
                1 => (
                    "fmi2GetRealStatus",
                    ffi::fmi2GetRealStatus(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut real },
                    ),
                ),
                2 => (
                    "fmi2GetIntegerStatus",
                    ffi::fmi2GetIntegerStatus(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut integer },
                    ),
                ),
                3 => (
                    "fmi2GetBooleanStatus",
                    ffi::fmi2GetBooleanStatus(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut boolean },
                    ),
                ),
                _ => (
                    "fmi2GetStringStatus",
                    ffi::fmi2GetStringStatus(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut string },
                    ),
                ),
            }
        };
        let raw = self.done(slot, function, raw);
        if let Some(live) = self.live(slot) {
            live.forbidden_when_poisoned(function, raw);
        }
        let supported = (which == 1 && kind == 2) || (which == 3 && kind == 3);
        if null_value || !(0..=3).contains(&kind) {
            // A NULL out-pointer or a value that is no fmi2StatusKind: bad input.
            assert_eq!(raw, ERROR, "{function}({kind}) with NULL {null_value}");
        } else if !supported {
            // A status this FMU cannot provide: Discard where the call is allowed at all.
            assert_ne!(raw, OK, "{function}({kind}) has nothing to report");
        }
        match which {
            1 if raw == OK => assert!(real.is_finite(), "{function}"),
            3 if raw == OK => assert!(boolean == 0 || boolean == 1, "{function}"),
            _ => {}
        }
    }

    fn debug_logging(&mut self) {
        let slot = self.pick();
        let c = self.component(slot);
        let on = c_int::from(self.input.bool());
        let n = usize::from(self.input.u8() % 5);
        let owned: Vec<Option<CString>> = (0..n)
            .map(|_| match self.input.u8() % 10 {
                k @ 0..=5 => Some(c_string(CATEGORIES[usize::from(k)].as_bytes())),
                6 => Some(c_string("%n%s%x ünï 100%".as_bytes())),
                7 => Some(c_string(b"")),
                8 => None,
                _ => {
                    let n = usize::from(self.input.u8() % 16);
                    Some(c_string(self.input.take(n)))
                }
            })
            .collect();
        let pointers: Vec<*const c_char> = owned
            .iter()
            .map(|c| c.as_ref().map_or(null(), |c| c.as_ptr()))
            .collect();
        let null_array = self.input.u8().is_multiple_of(8);
        // SAFETY: the array holds `n` pointers, each NULL or NUL-terminated, or is NULL.
        let raw = unsafe {
            ffi::fmi2SetDebugLogging(
                c,
                on,
                n,
                if null_array {
                    null()
                } else {
                    pointers.as_ptr()
                },
            )
        };
        let raw = self.done(slot, "fmi2SetDebugLogging", raw);
        if c.is_null() {
            return;
        }
        let declared = owned.iter().all(|c| {
            c.as_ref()
                .is_some_and(|c| CATEGORIES.iter().any(|d| d.as_bytes() == c.as_bytes()))
        });
        if (null_array && n > 0) || !declared {
            assert_eq!(
                raw, ERROR,
                "fmi2SetDebugLogging with a NULL or unknown category"
            );
        } else {
            assert_eq!(raw, OK, "fmi2SetDebugLogging of declared categories");
        }
    }

    /// Capabilities this FMU does not have, and Model Exchange functions: always fmi2Error.
    fn unsupported(&mut self) {
        let slot = self.pick();
        // A Model Exchange instance has these functions (`model_exchange.rs` calls them).
        if self.co_simulation_only(slot) {
            return;
        }
        let c = self.component(slot);
        let (vr, order, mut value) = ([1u32], [1i32], [0.0f64]);
        let mut flag = 0;
        // SAFETY: a live or NULL component; arrays of one element with length 1, or NULL.
        let (function, raw) = unsafe {
            match self.input.u8() % 10 {
                0 => (
                    "fmi2GetDirectionalDerivative",
                    ffi::fmi2GetDirectionalDerivative(
                        c,
                        vr.as_ptr(),
                        1,
                        vr.as_ptr(),
                        1,
                        value.as_ptr(),
                        value.as_mut_ptr(),
                    ),
                ),
                1 => (
                    "fmi2SetRealInputDerivatives",
                    ffi::fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), null()),
                ),
                2 => (
                    "fmi2GetRealOutputDerivatives",
                    ffi::fmi2GetRealOutputDerivatives(
                        c,
                        vr.as_ptr(),
                        1,
                        order.as_ptr(),
                        value.as_mut_ptr(),
                    ),
                ),
                3 => ("fmi2CancelStep", ffi::fmi2CancelStep(c)),
                4 => ("fmi2EnterEventMode", ffi::fmi2EnterEventMode(c)),
                5 => ("fmi2SetTime", ffi::fmi2SetTime(c, f64::NAN)),
                6 => (
                    "fmi2GetDerivatives",
                    ffi::fmi2GetDerivatives(c, value.as_mut_ptr(), 1),
                ),
                7 => (
                    "fmi2CompletedIntegratorStep",
                    ffi::fmi2CompletedIntegratorStep(c, 0, &mut flag, null_mut()),
                ),
                8 => (
                    "fmi2GetContinuousStates",
                    ffi::fmi2GetContinuousStates(c, null_mut(), 0),
                ),
                _ => (
                    "fmi2NewDiscreteStates",
                    ffi::fmi2NewDiscreteStates(c, null_mut()),
                ),
            }
        };
        self.done(slot, function, raw);
        must_fail(function, raw);
    }
}

fuzz_target!(|data: &[u8]| {
    // The two hosts outlive every instance (freed at the end of `run`).
    let logger = Harness::new(true);
    let silent = Harness::new(false);
    let logger3 = Harness3::default();
    let mut fuzz = Fuzz {
        input: Bytes(data),
        logger: &logger,
        silent: &silent,
        logger3: &logger3,
        slots: [None, None, None, None],
        pool: Vec::new(),
        budget: TIME_BUDGET,
    };
    fuzz.run();
});
