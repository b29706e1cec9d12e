//! FMI status codes and the error type safe code returns with `?` (after rust-fmi's split of
//! success and failure statuses); the boundary maps it back to `fmi2Status`.
#![forbid(unsafe_code)]

/// `fmi2Status`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
    /// fmi2Pending (never returned: steps are synchronous).
    Pending = 5,
}

impl Status {
    /// The log category of messages with this status.
    pub fn category(self) -> &'static str {
        match self {
            Self::Ok | Self::Pending => "logEvents",
            Self::Warning => "logStatusWarning",
            Self::Discard => "logStatusDiscard",
            Self::Error => "logStatusError",
            Self::Fatal => "logStatusFatal",
        }
    }
}

/// A call that did not succeed: its status and the message logged for it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Failure {
    /// Discard, Error or Fatal.
    pub status: Status,
    /// What was wrong, naming the value and the rule.
    pub message: String,
}

/// The result of a safe FMI operation.
pub type FmiResult<T = ()> = Result<T, Failure>;

/// An fmi2Error with a message.
pub fn error<T>(message: impl Into<String>) -> FmiResult<T> {
    Err(Failure {
        status: Status::Error,
        message: message.into(),
    })
}

/// An fmi2Discard with a message: the call could not do what was asked, the instance is
/// unchanged and stays usable.
pub fn discard<T>(message: impl Into<String>) -> FmiResult<T> {
    Err(Failure {
        status: Status::Discard,
        message: message.into(),
    })
}
