//! The part of the `extern "C"` boundary both versions share: what an instance handle points
//! to (the instance behind a re-entrancy guard), the call wrapper that catches every panic,
//! and the checked conversions of C arguments. With `fmi2::ffi` and `fmi3::ffi`, the only
//! `unsafe` in the crate.
//!
//! # Safety
//! Every function relies on the FMI contract: a non-NULL handle is one this library returned
//! and has not freed; every non-NULL array holds as many elements as its length argument
//! says; strings are NUL-terminated.
//!
//! A logger that calls back into the instance it is logging for is not supported. Such a
//! call (or one from a second thread while a call is in progress) does not alias the busy
//! instance: it returns an error, logs one message saying so (a logger that calls back from
//! that message too is refused silently, so nothing recurses), and changes nothing; freeing
//! the instance from inside the logger leaves it alive.
#![allow(unsafe_code, clippy::missing_safety_doc)]

use std::cell::UnsafeCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use super::instance::Instance;
use super::logging::LogSink;
use super::state_machine::Function;
use super::status::{error, FmiResult, Status};
use super::FmiVersion;

/// `text` as a C string, interior NULs replaced.
pub(crate) fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{FFFD}")).expect("interior NULs were replaced")
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_owned())
}

/// What an instance handle points to: the instance, behind a flag that makes a call arriving
/// while another is in progress (a logger calling back, a second thread) fail, not alias.
pub(crate) struct Component {
    busy: AtomicBool,
    /// Set while such a refusal is being logged: a logger that calls back from that message
    /// is refused without a message, so refusals cannot recurse.
    refusing: AtomicBool,
    /// For the refusal message: the instance, which holds its own sink, is borrowed then.
    logger: Option<Box<dyn LogSink>>,
    name: String,
    /// The instance's, for the C names in refusals, which cannot borrow the instance.
    version: FmiVersion,
    pub(crate) instance: UnsafeCell<Instance>,
}

/// Holds a component's `busy` flag; clears it when dropped, also on unwinding.
pub(crate) struct Busy<'a>(&'a AtomicBool);

impl Drop for Busy<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

impl Component {
    pub(crate) fn new(instance: Instance, logger: Option<Box<dyn LogSink>>) -> Self {
        Self {
            busy: AtomicBool::new(false),
            refusing: AtomicBool::new(false),
            logger,
            name: instance.name().to_owned(),
            version: instance.version(),
            instance: UnsafeCell::new(instance),
        }
    }

    /// The handle the host gets.
    pub(crate) fn into_handle(self) -> *mut c_void {
        Box::into_raw(Box::new(self)).cast::<c_void>()
    }

    /// The exclusive right to the instance, or None (logged) while another call holds it.
    fn enter(&self, function: Function) -> Option<Busy<'_>> {
        if self
            .busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .is_ok()
        {
            return Some(Busy(&self.busy));
        }
        if !self.refusing.swap(true, Ordering::AcqRel) {
            if let Some(logger) = &self.logger {
                let message = format!(
                    "{}: refused, another call on this instance is in progress \
                     (a logger must not call back into the instance it logs for); \
                     the instance is unchanged",
                    function.name_in(self.version)
                );
                let _ = catch_unwind(AssertUnwindSafe(|| {
                    logger.log(&self.name, Status::Error, "logStatusError", &message)
                }));
            }
            self.refusing.store(false, Ordering::Release);
        }
        None
    }
}

/// Runs `body` on the instance behind `c` as `function`; NULL is an error, a panic is Fatal,
/// a call while another on the same instance is in progress is an error.
pub(crate) fn with_instance<T>(
    c: *mut c_void,
    function: Function,
    body: impl FnOnce(&mut Instance) -> FmiResult<T>,
) -> Result<T, Status> {
    if c.is_null() {
        return Err(Status::Error);
    }
    // SAFETY: a non-NULL handle is, by the FMI contract, a pointer this library returned
    // from instantiation and has not freed. Only shared references to it are made here.
    let component = unsafe { &*c.cast::<Component>() };
    let Some(_busy) = component.enter(function) else {
        return Err(Status::Error);
    };
    // SAFETY: `_busy` holds the flag until this function returns, so this is the only
    // reference to the instance; a re-entrant call is refused by `enter` above.
    let instance = unsafe { &mut *component.instance.get() };
    match catch_unwind(AssertUnwindSafe(|| instance.call(function, body))) {
        Ok(result) => result,
        Err(payload) => {
            let what = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| instance.fail_fatally(function, &what)));
            Err(Status::Fatal)
        }
    }
}

/// Frees the instance behind `c` (NULL is ignored). From inside a call on the same instance
/// (its logger) it is refused and logged, and the instance stays alive.
///
/// # Safety
/// `c` is NULL or a handle this library returned and has not freed.
pub(crate) unsafe fn free(c: *mut c_void, function: Function) {
    if c.is_null() {
        return;
    }
    {
        // SAFETY: `c` came from `Component::into_handle` and is not freed yet.
        let component = unsafe { &*c.cast::<Component>() };
        match component.enter(function) {
            // Held until the box is taken: nothing else can be using it then.
            Some(busy) => std::mem::forget(busy),
            // From inside a call on this instance (its logger): freeing would pull the
            // instance from under that call. Refused and logged; it stays alive.
            None => return,
        }
    }
    // SAFETY: as above, and the host frees it once; the busy flag is held, so no call on it
    // is in progress.
    let component = unsafe { Box::from_raw(c.cast::<Component>()) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(component)));
}

/// A slice from a C array; NULL is allowed only when the length is zero.
///
/// # Safety
/// A non-NULL `ptr` must point to `len` initialised values that outlive the call.
pub(crate) unsafe fn slice<'a, T>(ptr: *const T, len: usize, what: &str) -> FmiResult<&'a [T]> {
    if len == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        error(format!("{what} is NULL but its length is {len}"))
    } else if len > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        error(format!("{what} has an impossible length {len}"))
    } else {
        // SAFETY: non-NULL, length in range; validity is the caller's contract above.
        Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
    }
}

/// A mutable slice from a C array; NULL is allowed only when the length is zero.
///
/// # Safety
/// A non-NULL `ptr` must point to `len` writable values that outlive the call.
pub(crate) unsafe fn slice_mut<'a, T>(
    ptr: *mut T,
    len: usize,
    what: &str,
) -> FmiResult<&'a mut [T]> {
    if len == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        error(format!("{what} is NULL but its length is {len}"))
    } else if len > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        error(format!("{what} has an impossible length {len}"))
    } else {
        // SAFETY: non-NULL, length in range; validity is the caller's contract above.
        Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
    }
}

/// A writable out-parameter.
///
/// # Safety
/// A non-NULL `ptr` must be valid for writes.
pub(crate) unsafe fn out<'a, T>(ptr: *mut T, what: &str) -> FmiResult<&'a mut T> {
    if ptr.is_null() {
        error(format!("{what} is NULL"))
    } else {
        // SAFETY: non-NULL; validity is the caller's contract above.
        Ok(unsafe { &mut *ptr })
    }
}

/// A C string argument, or None for NULL.
///
/// # Safety
/// A non-NULL `ptr` must be NUL-terminated.
pub(crate) unsafe fn text(ptr: *const c_char) -> Option<String> {
    // SAFETY: non-NULL, NUL-terminated by the caller's contract.
    (!ptr.is_null()).then(|| {
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned()
    })
}

/// The bytes of each C string in `values` (without the NUL), which must all be non-NULL.
///
/// # Safety
/// Each non-NULL entry must be NUL-terminated and outlive the call.
pub(crate) unsafe fn c_texts<'a>(values: &[*const c_char], what: &str) -> FmiResult<Vec<&'a [u8]>> {
    let mut texts = Vec::with_capacity(values.len());
    for (i, pointer) in values.iter().enumerate() {
        if pointer.is_null() {
            return error(format!("{what}[{i}] is NULL"));
        }
        // SAFETY: non-NULL, NUL-terminated by the caller's contract.
        texts.push(unsafe { CStr::from_ptr(*pointer) }.to_bytes());
    }
    Ok(texts)
}

/// Writes the address of each of `texts` into `values` (as many as both hold).
pub(crate) fn text_pointers(texts: &[CString], values: &mut [*const c_char]) {
    for (value, text) in values.iter_mut().zip(texts) {
        *value = text.as_ptr();
    }
}

/// An FMU state handle: the address of the boxed state, or None for NULL.
pub(crate) fn handle(state: *mut c_void) -> Option<usize> {
    (!state.is_null()).then_some(state as usize)
}

/// Checks that the category names at `categories` are strings, and collects them.
///
/// # Safety
/// `categories` holds `n` C strings or NULLs by the FMI contract.
pub(crate) unsafe fn category_names(
    categories: *const *const c_char,
    n: usize,
) -> FmiResult<Vec<String>> {
    // SAFETY: the caller's contract above.
    let pointers = unsafe { slice(categories, n, "categories") }?;
    let mut names = Vec::with_capacity(pointers.len());
    for pointer in pointers {
        // SAFETY: each entry is a NUL-terminated string or NULL.
        match unsafe { text(*pointer) } {
            Some(name) => names.push(name),
            None => return error("a category name is NULL"),
        }
    }
    Ok(names)
}
