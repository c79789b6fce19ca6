//! Fault injection, for the robustness tests (docs/robustness.md): the environment variable
//! `VIBROCONTACT_FAULT`, read once when the explorer starts, makes it fail on purpose so that
//! its recovery can be tested from outside. Unset, or set to anything else, it does nothing.
//!
//! - `ui-panic`: the UI thread panics after drawing its first frame; the terminal must be
//!   restored and a short report printed.
//! - `worker-panic`: the worker panics on its first request; the UI must keep running, with the
//!   error in the status line, and the next request must be computed.

/// The environment variable that injects a fault.
pub const VARIABLE: &str = "VIBROCONTACT_FAULT";

/// A fault to inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Fault {
    /// None: the explorer as users run it.
    #[default]
    None,
    /// Panic on the UI thread after the first frame.
    UiPanic,
    /// Panic in the worker on its first request.
    WorkerPanic,
}

impl Fault {
    /// The fault `VIBROCONTACT_FAULT` asks for.
    pub fn from_env() -> Self {
        Self::named(std::env::var(VARIABLE).ok().as_deref())
    }

    /// The fault a value of the variable names.
    fn named(value: Option<&str>) -> Self {
        match value {
            Some("ui-panic") => Fault::UiPanic,
            Some("worker-panic") => Fault::WorkerPanic,
            _ => Fault::None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_two_names_inject_a_fault() {
        assert_eq!(Fault::named(Some("ui-panic")), Fault::UiPanic);
        assert_eq!(Fault::named(Some("worker-panic")), Fault::WorkerPanic);
        for other in [None, Some(""), Some("UI-PANIC"), Some("panic"), Some("1")] {
            assert_eq!(Fault::named(other), Fault::None, "{other:?}");
        }
    }
}
