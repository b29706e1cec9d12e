//! The FMI 3.0 calls but the state ones (`states.rs`): instantiation with right and wrong
//! tokens and arguments, initialisation with valid and bad tolerance, start and stop times,
//! the lifecycle, fmi3DoStep with its out-parameters (NULL ones too), the getters and setters
//! of every type, debug logging, and the functions of interfaces the FMU does not implement.

use std::collections::HashMap;
use std::ffi::{c_char, c_int, CString};
use std::ptr::{null, null_mut};

use wmr_fmi_harness::fmi3::{absent_types, never_allowed, unsupported_capabilities};
use wmr_tracking::core::{FmiVersion, Interface};
use wmr_tracking::fmi2::logging::CATEGORIES;
use wmr_tracking::fmi2::variables::{variable, Causality, Fmu, Kind, Var, ENUM_TYPES, TIME_VR};
use wmr_tracking::fmi3::ffi;

use super::states::{Api, Handle};
use super::{
    boolean_type, c_string, check, fmu_of_choice, must_fail, real_type, refs, string_type, Fuzz,
    Live, CRC_AT, ERROR, HEADER_LEN, MIN_STEP_SIZE, OK, SLOTS,
};

const V3: FmiVersion = FmiVersion::Fmi3;

fn int32_type(kind: &Kind) -> bool {
    matches!(kind, Kind::Integer { .. })
}

fn enumeration_type(kind: &Kind) -> bool {
    matches!(kind, Kind::Enumeration { .. })
}

/// Whether `vr` is a variable of `fmu` that an FMI 3.0 getter (or setter) of `types` may
/// access; the getters of Float64 also read the independent variable `time`.
fn accessible3(fmu: Fmu, vr: u32, types: fn(&Kind) -> bool, setter: bool) -> bool {
    let float64 = Kind::Real {
        start: None,
        unit: None,
        min: None,
        max: None,
    };
    if vr == TIME_VR && !setter && types(&float64) {
        return true;
    }
    variable(vr)
        .and_then(|v| v.in_fmu(fmu))
        .is_some_and(|v| types(&v.kind) && !(setter && v.causality == Causality::Output))
}

/// Reads every output of `fmu` from `c` through FMI 3.0 (Float64, Int32, Int64, Boolean):
/// the first status that is not OK (later getters are not called), or OK, and the values as
/// bits, so that two reads compare bit for bit.
pub(super) fn outputs_of(c: Handle, fmu: Fmu) -> (c_int, Vec<u64>) {
    let mut bits = Vec::new();
    let reals = refs(fmu, Causality::Output, real_type);
    let mut values = vec![0.0f64; reals.len()];
    // SAFETY: a live instance; every array holds the length passed.
    let raw = unsafe {
        ffi::fmi3GetFloat64(
            c,
            reals.as_ptr(),
            reals.len(),
            values.as_mut_ptr(),
            reals.len(),
        )
    };
    if raw != OK {
        return (raw, bits);
    }
    bits.extend(values.iter().map(|v| v.to_bits()));
    let integers = refs(fmu, Causality::Output, int32_type);
    let mut values = vec![0i32; integers.len()];
    // SAFETY: as above.
    let raw = unsafe {
        let n = integers.len();
        ffi::fmi3GetInt32(c, integers.as_ptr(), n, values.as_mut_ptr(), n)
    };
    if raw != OK {
        return (raw, bits);
    }
    bits.extend(values.iter().map(|v| *v as u64));
    let enumerations = refs(fmu, Causality::Output, enumeration_type);
    let mut values = vec![0i64; enumerations.len()];
    // SAFETY: as above.
    let raw = unsafe {
        let n = enumerations.len();
        ffi::fmi3GetInt64(c, enumerations.as_ptr(), n, values.as_mut_ptr(), n)
    };
    if raw != OK {
        return (raw, bits);
    }
    bits.extend(values.iter().map(|v| *v as u64));
    let booleans = refs(fmu, Causality::Output, boolean_type);
    let mut values = vec![0u8; booleans.len()];
    // SAFETY: as above.
    let raw = unsafe {
        let n = booleans.len();
        ffi::fmi3GetBoolean(c, booleans.as_ptr(), n, values.as_mut_ptr(), n)
    };
    if raw == OK {
        bits.extend(values.iter().map(|v| u64::from(*v)));
    }
    (raw, bits)
}

/// The serialised state of `c` now (got, serialised and freed again: the instance is not
/// changed), to compare before and after a refused setter.
fn serialised(c: Handle) -> Vec<u8> {
    let api = Api(V3);
    let mut state: Handle = null_mut();
    let mut size = 0usize;
    // SAFETY: a live instance, local out-pointers and a buffer of `size` bytes.
    unsafe {
        assert_eq!(check("fmi3GetFMUState", api.get(c, &mut state)), OK);
        assert_eq!(
            check("fmi3SerializedFMUStateSize", api.size(c, state, &mut size)),
            OK
        );
        let mut bytes = vec![0u8; size];
        let raw = api.serialize(c, state, bytes.as_mut_ptr(), size);
        assert_eq!(check("fmi3SerializeFMUState", raw), OK);
        assert_eq!(check("fmi3FreeFMUState", api.free(c, &mut state)), OK);
        bytes
    }
}

/// Whether two serialised states hold the same, but for the machine state (the payload's
/// first byte: the first field of the state, a one-byte variant index) and so the CRC. The
/// header up to the CRC (marker, format, token, length) must be the same.
fn same_but_machine_state(before: &[u8], after: &[u8]) -> bool {
    before.len() == after.len()
        && before.len() > HEADER_LEN
        && before[..CRC_AT] == after[..CRC_AT]
        && before[HEADER_LEN + 1..] == after[HEADER_LEN + 1..]
}

/// A typed FMI 3.0 setter and getter (`fmi3SetInt32`, `fmi3GetInt32`, …).
type Setter<T> =
    unsafe extern "C" fn(ffi::fmi3Instance, *const u32, usize, *const T, usize) -> c_int;
type Getter<T> = unsafe extern "C" fn(ffi::fmi3Instance, *const u32, usize, *mut T, usize) -> c_int;

/// A value-reference array as the fuzzer chose it, and the values' array length FMI 3.0
/// passes beside it: mostly the same, now and then one more or one less.
struct Access {
    vrs: Option<Vec<u32>>,
    n: usize,
    n_values: usize,
    with_values: bool,
}

impl Access {
    fn vr_ptr(&self) -> *const u32 {
        self.vrs.as_ref().map_or(null(), |v| v.as_ptr())
    }

    /// One typed setter or getter call with these arrays (the values NULL where the access
    /// says so): the function's name and its status.
    ///
    /// # Safety
    /// `c` is NULL or a live instance; `values` holds `n_values` elements when given.
    unsafe fn call<T>(
        &self,
        c: ffi::fmi3Instance,
        values: &mut [T],
        set: Option<(&'static str, Setter<T>)>,
        get: (&'static str, Getter<T>),
    ) -> (&'static str, c_int) {
        // SAFETY: the caller's contract; every non-NULL array holds the length passed with it.
        unsafe {
            match set {
                Some((name, setter)) => {
                    let v = if self.with_values {
                        values.as_ptr()
                    } else {
                        null()
                    };
                    (name, setter(c, self.vr_ptr(), self.n, v, self.n_values))
                }
                None => {
                    let v = if self.with_values {
                        values.as_mut_ptr()
                    } else {
                        null_mut()
                    };
                    (get.0, (get.1)(c, self.vr_ptr(), self.n, v, self.n_values))
                }
            }
        }
    }

    /// The Error every FMI 3.0 getter and setter owes for these arrays and lengths.
    fn bad(&self) -> bool {
        self.n_values != self.n
            || (self.n > 0 && self.vrs.is_none())
            || (self.n_values > 0 && !self.with_values)
    }
}

impl Fuzz<'_> {
    fn live3(&mut self, slot: Option<usize>) -> Option<&mut Live> {
        self.live(slot).filter(|l| l.version == V3)
    }

    fn access(&mut self) -> Access {
        let (vrs, n) = self.vrs();
        let n_values = match self.input.u8() % 16 {
            0 => n + 1,
            1 => n.saturating_sub(1),
            _ => n,
        };
        let with_values = !self.input.u8().is_multiple_of(8);
        Access {
            vrs,
            n,
            n_values,
            with_values,
        }
    }

    /// Whether the access names a value reference the slot's FMU has no variable of that
    /// `types` may access (for a setter: no output either): such a call is Error.
    fn foreign3(
        &mut self,
        slot: Option<usize>,
        access: &Access,
        types: fn(&Kind) -> bool,
        setter: bool,
    ) -> bool {
        match (self.live3(slot).map(|l| l.fmu), &access.vrs) {
            (Some(fmu), Some(vrs)) => vrs.iter().any(|vr| !accessible3(fmu, *vr, types, setter)),
            _ => false,
        }
    }

    /// The common oracles of an FMI 3.0 getter or setter's status.
    fn accessed(
        &mut self,
        slot: Option<usize>,
        function: &str,
        raw: c_int,
        access: &Access,
        foreign: bool,
    ) -> c_int {
        let raw = self.done(slot, function, raw);
        if access.bad() {
            assert_eq!(raw, ERROR, "{function} with bad arrays or lengths");
        }
        if foreign {
            assert_eq!(
                raw, ERROR,
                "{function} of a value reference it cannot access"
            );
        }
        if let Some(live) = self.live3(slot) {
            live.forbidden_when_poisoned(function, raw);
        }
        raw
    }

    /// The serialised state before a setter, when the input asks for the check that a
    /// refused setter stores nothing.
    fn before_setter(&mut self, slot: Option<usize>) -> Option<Vec<u8>> {
        let verify = self.input.u8().is_multiple_of(4);
        let c = self.component(slot);
        (verify && self.live3(slot).is_some()).then(|| serialised(c))
    }

    /// After a setter: refused, it stored nothing; accepted, the values read back (when the
    /// input asks, and the getter is allowed now).
    fn after_setter(
        &mut self,
        slot: Option<usize>,
        function: &str,
        raw: c_int,
        before: Option<Vec<u8>>,
    ) {
        if raw == ERROR {
            if let Some(before) = before {
                let after = serialised(self.component(slot));
                assert!(
                    same_but_machine_state(&before, &after),
                    "a refused {function} changed the instance's state"
                );
            }
        }
    }

    /// Whether to read values back after an accepted setter (the getter may be forbidden in
    /// the instance's state, which then moves to Error: so only now and then).
    fn read_back(&mut self, raw: c_int) -> bool {
        let asked = self.input.u8().is_multiple_of(4);
        raw == OK && asked
    }

    pub(super) fn instantiate3(&mut self) {
        let slot = usize::from(self.input.u8()) % SLOTS;
        self.free_slot(slot);
        let name: Option<CString> = match self.input.u8() % 6 {
            0 | 1 => Some(c_string(b"robot3")),
            2 => Some(c_string(b"")),
            3 => None,
            4 => {
                let n = usize::from(self.input.u8() % 24);
                Some(c_string(self.input.take(n)))
            }
            _ => Some(c_string("robot %n%s%x 100% ünïcødé".as_bytes())),
        };
        let token_choice = self.input.u8();
        let fmu = fmu_of_choice(token_choice);
        let token: Option<CString> = match (fmu, token_choice % 6) {
            (Some(fmu), _) => Some(c_string(wmr_tracking::instantiation_token(fmu).as_bytes())),
            // FMI 2.0's GUID of an FMU is no FMI 3.0 token.
            (None, 2) => Some(c_string(
                wmr_tracking::guid(Fmu::ALL[usize::from(self.input.u8()) % 3]).as_bytes(),
            )),
            _ => None,
        };
        let resource_path = match self.input.u8() % 3 {
            0 => null(),
            1 => c"file:///nonexistent/".as_ptr(),
            _ => c"%s%n".as_ptr(),
        };
        let visible = self.input.u8();
        let logging_on = self.input.u8() % 3;
        // A byte that is neither 0 nor 1 is true, as for C's bool.
        let event_mode_used = match self.input.u8() % 8 {
            0 => 1,
            1 => self.input.u8(),
            _ => 0,
        };
        let early_return_allowed = self.input.u8() % 3;
        let required: Vec<u32> = match self.input.u8() % 8 {
            0 => vec![self.input.vr(); 1 + usize::from(self.input.u8() % 3)],
            _ => Vec::new(),
        };
        let required_ptr = match self.input.u8() % 2 {
            0 if required.is_empty() => null(),
            _ => required.as_ptr(),
        };
        let with_logger = !self.input.u8().is_multiple_of(4);
        let (environment, logger) = self.logger3.logger();
        let valid = name.as_ref().is_some_and(|n| !n.as_bytes().is_empty())
            && fmu.is_some()
            && event_mode_used == 0
            && required.is_empty();
        // SAFETY: every pointer is NULL or live for the call; the required array holds its
        // length; the environment is the FMI 3.0 host's log, which outlives every slot.
        let c = unsafe {
            if super::tracing() {
                eprintln!("fmi3InstantiateCoSimulation({name:?}, {token:?}) into slot {slot}");
            }
            ffi::fmi3InstantiateCoSimulation(
                name.as_ref().map_or(null(), |n| n.as_ptr()),
                token.as_ref().map_or(null(), |t| t.as_ptr()),
                resource_path,
                visible,
                logging_on,
                event_mode_used,
                early_return_allowed,
                required_ptr,
                required.len(),
                if with_logger { environment } else { null_mut() },
                with_logger.then_some(logger),
                None,
            )
        };
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi3InstantiateCoSimulation returned {c:?} for name {name:?}, token {token:?}, \
             eventModeUsed {event_mode_used}, {} required intermediate variables",
            required.len()
        );
        if c.is_null() {
            return;
        }
        // A usable instance: an empty fmi3SetFloat64 is allowed right after instantiation.
        // SAFETY: a fresh instance; NULL arrays with lengths 0.
        let raw = unsafe { ffi::fmi3SetFloat64(c, null(), 0, null(), 0) };
        assert_eq!(check("fmi3SetFloat64", raw), OK, "a fresh instance works");
        self.slots[slot] = Some(Live {
            c,
            fmu: fmu.expect("valid"),
            version: V3,
            interface: Interface::CoSimulation,
            time: Some(0.0),
            poisoned: Some(false),
            states: Vec::new(),
            forged: false,
        });
    }

    pub(super) fn enter_initialization_mode3(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let tolerance_defined = self.input.u8() % 3;
        let tolerance = self.input.real();
        let start = self.input.real();
        let stop_defined = self.input.u8() % 3;
        let stop = match self.input.u8() % 3 {
            0 => self.input.real(),
            _ => start + f64::from(self.input.u16()) / 100.0,
        };
        // SAFETY: a live or NULL instance; no pointers.
        let raw = unsafe {
            ffi::fmi3EnterInitializationMode(
                c,
                tolerance_defined,
                tolerance,
                start,
                stop_defined,
                stop,
            )
        };
        let function = "fmi3EnterInitializationMode";
        let raw = self.done(slot, function, raw);
        let bad_tolerance = tolerance_defined != 0 && !(tolerance.is_finite() && tolerance > 0.0);
        let bad_stop = stop_defined != 0 && !(stop.is_finite() && stop >= start);
        if bad_tolerance || !start.is_finite() || bad_stop {
            assert_eq!(
                raw, ERROR,
                "{function}(tolerance {tolerance_defined} {tolerance}, start {start}, stop \
                 {stop_defined} {stop})"
            );
        }
        if let Some(live) = self.live3(slot) {
            live.forbidden_when_poisoned(function, raw);
            if raw == OK {
                live.time = Some(start);
            }
        }
    }

    pub(super) fn lifecycle3(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let which = self.input.u8() % 3;
        // SAFETY: a live or NULL instance; no pointers.
        let (function, raw) = unsafe {
            match which {
                0 => (
                    "fmi3ExitInitializationMode",
                    ffi::fmi3ExitInitializationMode(c),
                ),
                1 => ("fmi3Terminate", ffi::fmi3Terminate(c)),
                _ => ("fmi3Reset", ffi::fmi3Reset(c)),
            }
        };
        let raw = self.done(slot, function, raw);
        if let Some(live) = self.live3(slot) {
            if which == 2 {
                assert_eq!(raw, OK, "fmi3Reset is allowed in every state but Fatal");
                live.poisoned = Some(false);
                live.forged = false;
                live.time = Some(0.0);
            } else {
                live.forbidden_when_poisoned(function, raw);
            }
        }
    }

    pub(super) fn do_step3(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let mut known = self.live3(slot).and_then(|l| l.time);
        // A restored state of unknown time: read the independent variable (this may fail,
        // and then the step fails too).
        if known.is_none() && !c.is_null() && self.input.bool() {
            let mut t = [f64::NAN];
            // SAFETY: a live instance, one value reference and one value.
            let raw = unsafe { ffi::fmi3GetFloat64(c, &TIME_VR, 1, t.as_mut_ptr(), 1) };
            if self.done(slot, "fmi3GetFloat64", raw) == OK {
                known = Some(t[0]);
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
        let no_set_prior = self.input.u8();
        // Each out-parameter NULL now and then: fmi3DoStep must then fail.
        let nulls = match self.input.u8() % 4 {
            0 => self.input.u8(),
            _ => 0,
        };
        let (mut event, mut terminate, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let any_null = nulls & 0xF != 0;
        // SAFETY: a live or NULL instance; each out-pointer is a local or NULL.
        let raw = unsafe {
            ffi::fmi3DoStep(
                c,
                current,
                h,
                no_set_prior,
                if nulls & 1 != 0 {
                    null_mut()
                } else {
                    &mut event
                },
                if nulls & 2 != 0 {
                    null_mut()
                } else {
                    &mut terminate
                },
                if nulls & 4 != 0 {
                    null_mut()
                } else {
                    &mut early
                },
                if nulls & 8 != 0 {
                    null_mut()
                } else {
                    &mut last
                },
            )
        };
        let raw = self.done(slot, "fmi3DoStep", raw);
        if any_null || !h.is_finite() || h <= 0.0 || !current.is_finite() {
            assert_eq!(
                raw, ERROR,
                "fmi3DoStep({current}, {h}) with NULLs {nulls:#x}"
            );
        }
        let Some(live) = self.live3(slot) else {
            return;
        };
        live.forbidden_when_poisoned("fmi3DoStep", raw);
        let end = current + h;
        if raw == OK || raw == super::DISCARD {
            assert_eq!(
                (event, early),
                (0, 0),
                "no events and no early return, ever"
            );
        }
        if raw == OK {
            if !live.forged {
                assert_eq!(terminate, 0, "a step made asks to go on");
            }
            assert_eq!(
                last.to_bits(),
                end.to_bits(),
                "lastSuccessfulTime of a step made is its end"
            );
            live.time = Some(end);
        } else if raw == super::DISCARD {
            assert_eq!(terminate, 1, "a discarded step asks to terminate");
            assert!(
                live.forged || (last.is_finite() && last <= end),
                "lastSuccessfulTime {last} of a discarded step to {end}"
            );
        }
    }

    pub(super) fn get_float64(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let access = self.access();
        const SENTINEL: u64 = 0x7ff4_dead_beef_0003;
        let mut values = vec![f64::from_bits(SENTINEL); access.n_values];
        let values_ptr = if access.with_values {
            values.as_mut_ptr()
        } else {
            null_mut()
        };
        // SAFETY: every non-NULL array holds the length passed with it.
        let raw = unsafe {
            ffi::fmi3GetFloat64(c, access.vr_ptr(), access.n, values_ptr, access.n_values)
        };
        let foreign = self.foreign3(slot, &access, real_type, false);
        let raw = self.accessed(slot, "fmi3GetFloat64", raw, &access, foreign);
        if raw == OK && access.with_values {
            assert!(
                values.iter().all(|v| v.to_bits() != SENTINEL),
                "fmi3GetFloat64 returned OK without writing every value"
            );
        }
    }

    /// One Float64 value the fuzzer sets: any value, but a step size no smaller than
    /// MIN_STEP_SIZE (tiny steps only make the fuzzer slow).
    fn float64_for(&mut self, vr: u32) -> f64 {
        let value = self.input.real();
        if vr == Var::StepSize as u32 && value > 0.0 && value < MIN_STEP_SIZE {
            MIN_STEP_SIZE
        } else {
            value
        }
    }

    pub(super) fn set_float64(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let access = self.access();
        let chosen = access.vrs.clone().unwrap_or_default();
        let values: Vec<f64> = (0..access.n_values)
            .map(|k| {
                let vr = chosen.get(k).copied().unwrap_or(0);
                self.float64_for(vr)
            })
            .collect();
        let before = self.before_setter(slot);
        let values_ptr = if access.with_values {
            values.as_ptr()
        } else {
            null()
        };
        // SAFETY: every non-NULL array holds the length passed with it.
        let raw = unsafe {
            ffi::fmi3SetFloat64(c, access.vr_ptr(), access.n, values_ptr, access.n_values)
        };
        let foreign = self.foreign3(slot, &access, real_type, true);
        let raw = self.accessed(slot, "fmi3SetFloat64", raw, &access, foreign);
        if values.iter().any(|v| !v.is_finite()) && access.with_values {
            assert_eq!(raw, ERROR, "fmi3SetFloat64 of a non-finite value");
        }
        self.after_setter(slot, "fmi3SetFloat64", raw, before);
        if self.read_back(raw) {
            self.float64_reads_back(slot, &chosen, &values);
        }
    }

    /// After an accepted fmi3SetFloat64 of `values` to `vrs`: each reads back bit for bit
    /// (the last value set to it), when the getter is allowed.
    fn float64_reads_back(&mut self, slot: Option<usize>, vrs: &[u32], values: &[f64]) {
        let c = self.component(slot);
        let mut got = vec![f64::NAN; vrs.len()];
        // SAFETY: a live instance; both arrays hold `vrs.len()` elements.
        let raw =
            unsafe { ffi::fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), got.as_mut_ptr(), vrs.len()) };
        if self.done(slot, "fmi3GetFloat64", raw) != OK {
            return;
        }
        let last: HashMap<u32, u64> = vrs
            .iter()
            .zip(values)
            .map(|(r, v)| (*r, v.to_bits()))
            .collect();
        for (vr, value) in vrs.iter().zip(&got) {
            assert_eq!(
                value.to_bits(),
                last[vr],
                "value reference {vr} reads back {value} after fmi3SetFloat64"
            );
        }
    }

    /// fmi3GetInt32 or fmi3SetInt32: the only Int32 variable is an output, so every setter
    /// of a value is refused.
    pub(super) fn int32(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let access = self.access();
        let set = self.input.bool();
        const SENTINEL: i32 = i32::MIN + 3;
        let mut values: Vec<i32> = (0..access.n_values)
            .map(|_| match self.input.u8() % 4 {
                0 => self.input.u32() as i32,
                _ => i32::from(self.input.u8() % 5),
            })
            .collect();
        if !set {
            values.fill(SENTINEL);
        }
        let before = if set { self.before_setter(slot) } else { None };
        let setter = ("fmi3SetInt32", ffi::fmi3SetInt32 as Setter<_>);
        // SAFETY: a live instance or NULL; `values` holds `n_values` elements.
        let (function, raw) = unsafe {
            access.call(
                c,
                &mut values,
                set.then_some(setter),
                ("fmi3GetInt32", ffi::fmi3GetInt32),
            )
        };
        let foreign = self.foreign3(slot, &access, int32_type, set);
        let raw = self.accessed(slot, function, raw, &access, foreign);
        if set {
            if access.n > 0 {
                assert_eq!(raw, ERROR, "fmi3SetInt32: this FMU has no Int32 to set");
            }
            self.after_setter(slot, function, raw, before);
        } else if raw == OK && access.with_values {
            assert!(values.iter().all(|v| *v != SENTINEL), "unwritten Int32");
        }
    }

    /// fmi3GetInt64 or fmi3SetInt64: the Enumerations (items and other values).
    pub(super) fn int64(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let access = self.access();
        let set = self.input.bool();
        const SENTINEL: i64 = i64::MIN + 3;
        let mut values: Vec<i64> = (0..access.n_values)
            .map(|_| match self.input.u8() % 4 {
                0 => self.input.u64() as i64,
                _ => i64::from(self.input.u8() % 5),
            })
            .collect();
        if !set {
            values.fill(SENTINEL);
        }
        let before = if set { self.before_setter(slot) } else { None };
        let setter = ("fmi3SetInt64", ffi::fmi3SetInt64 as Setter<_>);
        // SAFETY: a live instance or NULL; `values` holds `n_values` elements.
        let (function, raw) = unsafe {
            access.call(
                c,
                &mut values,
                set.then_some(setter),
                ("fmi3GetInt64", ffi::fmi3GetInt64),
            )
        };
        let foreign = self.foreign3(slot, &access, enumeration_type, set);
        let raw = self.accessed(slot, function, raw, &access, foreign);
        if !set {
            if raw == OK && access.with_values {
                assert!(values.iter().all(|v| *v != SENTINEL), "unwritten Int64");
            }
            return;
        }
        let vrs = access.vrs.clone().unwrap_or_default();
        let not_items = access.with_values
            && vrs.iter().zip(&values).any(|(vr, value)| {
                variable(*vr).is_some_and(|v| match v.kind {
                    Kind::Enumeration { declared_type, .. } => ENUM_TYPES
                        .iter()
                        .find(|t| t.name == declared_type)
                        .is_some_and(|t| !t.items.iter().any(|i| i64::from(i.1) == *value)),
                    _ => false,
                })
            });
        if not_items {
            assert_eq!(raw, ERROR, "fmi3SetInt64 of a value that is no item");
        }
        self.after_setter(slot, function, raw, before);
        if self.read_back(raw) {
            let mut got = vec![SENTINEL; vrs.len()];
            // SAFETY: a live instance; both arrays hold `vrs.len()` elements.
            let raw = unsafe {
                ffi::fmi3GetInt64(c, vrs.as_ptr(), vrs.len(), got.as_mut_ptr(), vrs.len())
            };
            if self.done(slot, "fmi3GetInt64", raw) == OK {
                let last: HashMap<u32, i64> = vrs.iter().copied().zip(values).collect();
                for (vr, value) in vrs.iter().zip(&got) {
                    assert_eq!(*value, last[vr], "{vr} reads back after fmi3SetInt64");
                }
            }
        }
    }

    /// fmi3GetBoolean or fmi3SetBoolean: any byte but 0 sets true; the getter writes 0 or 1.
    pub(super) fn boolean3(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let access = self.access();
        let set = self.input.bool();
        let mut values: Vec<u8> = (0..access.n_values)
            .map(|_| match self.input.u8() % 4 {
                0 => self.input.u8(),
                k => k % 2,
            })
            .collect();
        if !set {
            values.fill(7);
        }
        let before = if set { self.before_setter(slot) } else { None };
        let setter = ("fmi3SetBoolean", ffi::fmi3SetBoolean as Setter<_>);
        // SAFETY: a live instance or NULL; `values` holds `n_values` elements.
        let (function, raw) = unsafe {
            access.call(
                c,
                &mut values,
                set.then_some(setter),
                ("fmi3GetBoolean", ffi::fmi3GetBoolean),
            )
        };
        let foreign = self.foreign3(slot, &access, boolean_type, set);
        let raw = self.accessed(slot, function, raw, &access, foreign);
        if !set {
            if raw == OK && access.with_values {
                assert!(
                    values.iter().all(|v| *v <= 1),
                    "fmi3GetBoolean wrote {values:?}: not false/true"
                );
            }
            return;
        }
        self.after_setter(slot, function, raw, before);
        let vrs = access.vrs.clone().unwrap_or_default();
        if self.read_back(raw) {
            let mut got = vec![7u8; vrs.len()];
            // SAFETY: a live instance; both arrays hold `vrs.len()` elements.
            let raw = unsafe {
                ffi::fmi3GetBoolean(c, vrs.as_ptr(), vrs.len(), got.as_mut_ptr(), vrs.len())
            };
            if self.done(slot, "fmi3GetBoolean", raw) == OK {
                let last: HashMap<u32, u8> = vrs
                    .iter()
                    .copied()
                    .zip(values.iter().map(|v| u8::from(*v != 0)))
                    .collect();
                for (vr, value) in vrs.iter().zip(&got) {
                    assert_eq!(*value, last[vr], "{vr} reads back after fmi3SetBoolean");
                }
            }
        }
    }

    /// Getters and setters of the types the FMU has no variable of (Float32, the other
    /// integers, String, Binary): a value reference is always refused; empty arrays are a
    /// call like any other getter or setter.
    pub(super) fn absent_types3(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let table = absent_types();
        let (function, call) = table[usize::from(self.input.u8()) % table.len()];
        if self.input.bool() {
            let vr = self.input.vr();
            let raw = call(c, vr);
            self.done(slot, function, raw);
            must_fail(function, raw);
            return;
        }
        // fmi3GetFloat32 and fmi3SetFloat32 with random arrays and lengths.
        let access = self.access();
        let set = self.input.bool();
        let mut read = vec![0.0f32; access.n_values];
        let floats = vec![f32::NAN; access.n_values];
        // SAFETY: every non-NULL array holds the length passed with it.
        let (function, raw) = unsafe {
            if set {
                let v = if access.with_values {
                    floats.as_ptr()
                } else {
                    null()
                };
                let raw = ffi::fmi3SetFloat32(c, access.vr_ptr(), access.n, v, access.n_values);
                ("fmi3SetFloat32", raw)
            } else {
                let v = if access.with_values {
                    read.as_mut_ptr()
                } else {
                    null_mut()
                };
                let raw = ffi::fmi3GetFloat32(c, access.vr_ptr(), access.n, v, access.n_values);
                ("fmi3GetFloat32", raw)
            }
        };
        let raw = self.accessed(slot, function, raw, &access, false);
        if access.n > 0 {
            assert_eq!(
                raw, ERROR,
                "{function} of {} values: the FMU has none",
                access.n
            );
        }
    }

    /// fmi3GetString and fmi3SetString on `slot` (an FMI 3.0 instance), mostly of
    /// `reference.table` with a random table, then often `reference.source = table`; a
    /// value set reads back the same bytes wherever a getter may read.
    pub(super) fn strings3(&mut self, slot: Option<usize>) {
        let c = self.component(slot);
        let mut access = self.access();
        if !self.input.u8().is_multiple_of(4) {
            (access.vrs, access.n, access.n_values) =
                (Some(vec![Var::ReferenceTable as u32]), 1, 1);
        }
        let set = self.input.bool();
        let foreign = self.foreign3(slot, &access, string_type, set);
        if set {
            let texts: Vec<CString> = (0..access.n_values)
                .map(|_| c_string(&self.input.table_text()))
                .collect();
            let pointers: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
            let v = if access.with_values {
                pointers.as_ptr()
            } else {
                null()
            };
            // SAFETY: every non-NULL array holds the length passed with it; every string is
            // NUL-terminated.
            let raw =
                unsafe { ffi::fmi3SetString(c, access.vr_ptr(), access.n, v, access.n_values) };
            let raw = self.accessed(slot, "fmi3SetString", raw, &access, foreign);
            if raw == OK && access.n == 1 && access.n_values == 1 {
                // Read back when the input asks (a getter is an Error in Instantiated).
                let read_back = self.read_back(raw);
                let mut out = [null::<c_char>()];
                // SAFETY: one value reference and a one-element out-array.
                let raw = read_back.then(|| unsafe {
                    ffi::fmi3GetString(c, access.vr_ptr(), 1, out.as_mut_ptr(), 1)
                });
                if raw.is_some_and(|raw| self.done(slot, "fmi3GetString", raw) == OK) {
                    // SAFETY: an Ok getter's pointer, valid until the next call.
                    let back = unsafe { std::ffi::CStr::from_ptr(out[0]) };
                    assert_eq!(back.to_bytes(), texts[0].as_bytes(), "a String reads back");
                }
                if self.input.bool() {
                    let source = [Var::ReferenceSource as u32];
                    // SAFETY: one value reference and one value.
                    let raw = unsafe { ffi::fmi3SetInt64(c, source.as_ptr(), 1, [3].as_ptr(), 1) };
                    self.done(slot, "fmi3SetInt64", raw);
                }
            }
        } else {
            let mut values: Vec<*const c_char> = vec![null(); access.n_values];
            let v = if access.with_values {
                values.as_mut_ptr()
            } else {
                null_mut()
            };
            // SAFETY: every non-NULL array holds the length passed with it.
            let raw =
                unsafe { ffi::fmi3GetString(c, access.vr_ptr(), access.n, v, access.n_values) };
            let raw = self.accessed(slot, "fmi3GetString", raw, &access, foreign);
            if raw == OK {
                assert!(
                    values.iter().all(|p| !p.is_null()),
                    "a successful fmi3GetString writes every element"
                );
            }
        }
    }

    /// Every function of an interface or capability the FMU lacks (Model Exchange,
    /// Scheduled Execution, clocks, Event Mode, Configuration Mode, derivatives, per-element
    /// dependencies): always Error; the other instantiations always NULL.
    pub(super) fn unsupported3(&mut self) {
        let slot = self.pick_of(V3);
        // A Model Exchange instance has these functions (`model_exchange.rs` calls them).
        if self.co_simulation_only(slot) {
            return;
        }
        let c = self.component(slot);
        let mut table = never_allowed();
        table.extend(unsupported_capabilities());
        let choice = usize::from(self.input.u8()) % (table.len() + 2);
        let (environment, logger) = self.logger3.logger();
        // SAFETY: live strings; the environment is the FMI 3.0 host's log.
        let other = unsafe {
            match choice.checked_sub(table.len()) {
                None => None,
                Some(0) => Some(ffi::fmi3InstantiateModelExchange(
                    c"me".as_ptr(),
                    c"{token}".as_ptr(),
                    null(),
                    0,
                    1,
                    environment,
                    Some(logger),
                )),
                _ => Some(ffi::fmi3InstantiateScheduledExecution(
                    c"se".as_ptr(),
                    null(),
                    null(),
                    0,
                    0,
                    null_mut(),
                    None,
                    None,
                    None,
                    None,
                )),
            }
        };
        if let Some(instance) = other {
            assert!(
                instance.is_null(),
                "Model Exchange and Scheduled Execution instantiate"
            );
            return;
        }
        let (function, call) = table[choice];
        let raw = call(c);
        self.done(slot, function, raw);
        // WmrPlant gives its Jacobian: an empty one is no error.
        let jacobian = self
            .live(slot)
            .is_some_and(|l| l.fmu.provides_directional_derivatives());
        if !(jacobian && function.ends_with("Derivative")) {
            must_fail(function, raw);
        }
    }

    pub(super) fn debug_logging3(&mut self) {
        let slot = self.pick_of(V3);
        let c = self.component(slot);
        let on = self.input.u8() % 3;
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
            ffi::fmi3SetDebugLogging(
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
        let raw = self.done(slot, "fmi3SetDebugLogging", raw);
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
                "fmi3SetDebugLogging with a NULL or unknown category"
            );
        } else {
            assert_eq!(raw, OK, "fmi3SetDebugLogging of declared categories");
        }
    }

    /// fmi3SetFloat64 of some of the instance's own inputs (the controller's measured state
    /// and `input.*`, the plant's torques, WmrTracking's `input.*`), mostly plausible
    /// values, some beyond the limits or special: accepted, they read back; refused, they
    /// stored nothing.
    pub(super) fn inputs3(&mut self) {
        let slot = self.pick_of(V3);
        let Some(fmu) = self.live3(slot).map(|l| l.fmu) else {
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
                0 | 1 => (f64::from(self.input.u16()) / 32768.0 - 1.0) * 2.0,
                2 => (f64::from(self.input.u16()) / 32768.0 - 1.0) * 200.0,
                _ => self.input.real(),
            })
            .collect();
        let before = self.before_setter(slot);
        // SAFETY: a live instance; both arrays hold `chosen.len()` elements.
        let raw = unsafe {
            ffi::fmi3SetFloat64(
                c,
                chosen.as_ptr(),
                chosen.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        let raw = self.done(slot, "fmi3SetFloat64", raw);
        if values.iter().any(|v| !v.is_finite()) {
            assert_eq!(raw, ERROR, "fmi3SetFloat64 of a non-finite input");
        }
        if let Some(live) = self.live3(slot) {
            live.forbidden_when_poisoned("fmi3SetFloat64", raw);
        }
        self.after_setter(slot, "fmi3SetFloat64", raw, before);
        if self.read_back(raw) {
            self.float64_reads_back(slot, &chosen, &values);
        }
    }
}
