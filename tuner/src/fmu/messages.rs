//! Captures what the FMU says through its logger callback, so a failed run can report the
//! model's own reason ("diverged at t = …") instead of a bare status code.
//!
//! `fmi-sys` forwards the FMU's `fmi2CallbackLogger` calls to the `log` facade under the module
//! path `logger` (the `fmi` crate its FMI 3.0 `logMessage` calls under `fmu`), on the thread that
//! made the FMI call. Each thread runs its own instances, so a
//! thread-local buffer holds exactly the messages of the run in progress on it.

use std::cell::RefCell;

/// At most this many messages are kept per run; a chatty FMU cannot grow memory without bound.
const KEEP: usize = 16;

thread_local! {
    static MESSAGES: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

struct Capture;

static CAPTURE: Capture = Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, record: &log::Record) {
        // fmi-sys forwards FMI 2.0's logger under `logger`, the crate FMI 3.0's under `fmu`.
        if !matches!(record.module_path(), Some("logger" | "fmu")) {
            return; // the importer's own debug output, not the FMU's
        }
        let line = format!("{}: {}", record.level(), record.args());
        MESSAGES.with(|m| {
            let mut m = m.borrow_mut();
            if m.len() == KEEP {
                m.remove(0);
            }
            m.push(line);
        });
    }

    fn flush(&self) {}
}

/// Routes the FMU's messages here; harmless if another logger is already installed.
pub fn install() {
    if log::set_logger(&CAPTURE).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
}

/// Forgets the messages of earlier runs on this thread.
pub fn clear() {
    MESSAGES.with(|m| m.borrow_mut().clear());
}

/// The FMU's reason for a failed call: its last error message without the level, the
/// function name and the "invalid parameter" preamble, e.g.
/// `limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5`; the error itself without one.
pub fn rule(error: &super::RunError) -> String {
    let messages = match error {
        super::RunError::Call { messages, .. } | super::RunError::Diverged { messages, .. } => {
            messages
        }
        super::RunError::OnPlant { .. } | super::RunError::InCase { .. } => {
            return error.to_string()
        }
    };
    let Some(last) = messages
        .iter()
        .rev()
        .find_map(|m| m.strip_prefix("ERROR: "))
    else {
        return error.to_string();
    };
    let text = match last.split_once(": ") {
        Some((function, rest)) if function.starts_with("fmi2") || function.starts_with("fmi3") => {
            rest
        }
        _ => last,
    };
    ["invalid parameters: ", "invalid parameter: "]
        .iter()
        .find_map(|preamble| text.strip_prefix(preamble))
        .unwrap_or(text)
        .to_owned()
}

/// The messages of the current run on this thread.
pub fn take() -> Vec<String> {
    MESSAGES.with(|m| std::mem::take(&mut *m.borrow_mut()))
}
