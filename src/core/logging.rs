//! Log categories and their filter; the sink that reaches the host's logger is supplied by
//! the boundary.
#![forbid(unsafe_code)]

use super::status::Status;

/// Where messages go: the host's `fmi2CallbackLogger`, or a test's collector.
pub trait LogSink {
    /// Delivers one finished message (no format directives are interpreted).
    fn log(&self, instance_name: &str, status: Status, category: &str, message: &str);
}

/// A sink that drops everything (a host that passed no logger).
pub struct NoLog;

impl LogSink for NoLog {
    fn log(&self, _: &str, _: Status, _: &str, _: &str) {}
}

/// The categories declared in modelDescription.xml, in order.
pub const CATEGORIES: &[&str] = &[
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logEvents",
    "logCalls",
];

/// Which categories are on.
///
/// Status categories (warnings, discards, errors, fatals) start on even when `loggingOn` is
/// false, so a host always learns why a call failed; the debug categories follow
/// `loggingOn`. `fmi2SetDebugLogging` can switch any of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CategoryFilter(u8);

impl CategoryFilter {
    /// The filter after fmi2Instantiate.
    pub fn new(logging_on: bool) -> Self {
        let status = 0b1111;
        Self(if logging_on {
            status | 0b11_0000
        } else {
            status
        })
    }

    /// Whether "logCalls" is on: asked at every call, without looking the name up.
    pub fn calls_enabled(self) -> bool {
        self.0 & Self::CALLS != 0
    }

    /// The bit of "logCalls", the last category.
    const CALLS: u8 = 1 << (CATEGORIES.len() - 1);

    /// Whether `category` is on.
    pub fn enabled(self, category: &str) -> bool {
        Self::bit(category).is_some_and(|bit| self.0 & bit != 0)
    }

    /// Switches every category.
    pub fn set_all(&mut self, on: bool) {
        self.0 = if on { 0b11_1111 } else { 0 };
    }

    /// Switches one category; false if the name is not declared.
    pub fn set(&mut self, category: &str, on: bool) -> bool {
        match Self::bit(category) {
            Some(bit) if on => self.0 |= bit,
            Some(bit) => self.0 &= !bit,
            None => return false,
        }
        true
    }

    fn bit(category: &str) -> Option<u8> {
        CATEGORIES
            .iter()
            .position(|c| *c == category)
            .map(|i| 1 << i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_on_without_debug_logging() {
        let filter = CategoryFilter::new(false);
        assert!(filter.enabled("logStatusError"));
        assert!(!filter.enabled("logCalls"));
        assert!(!filter.enabled("noSuchCategory"));
        let mut filter = CategoryFilter::new(true);
        assert!(filter.enabled("logEvents"));
        assert!(filter.set("logStatusError", false));
        assert!(!filter.enabled("logStatusError"));
        assert!(!filter.set("bogus", true));
    }

    #[test]
    fn the_calls_bit_is_the_log_calls_category() {
        let mut filter = CategoryFilter::new(false);
        assert!(!filter.calls_enabled());
        assert!(filter.set("logCalls", true));
        assert!(filter.calls_enabled());
        filter.set_all(false);
        assert!(!filter.calls_enabled());
        assert!(CategoryFilter::new(true).calls_enabled());
    }
}
