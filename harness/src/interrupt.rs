//! SIGINT and SIGTERM as a request to stop a run where it stands: the handler only records
//! the signal; the run loop looks at it between steps, writes a checkpoint and a summary
//! with the verdict `interrupted`, and the process exits with 128 + the signal's number
//! (130 for Ctrl-C, 143 for SIGTERM), as a shell reports a process the signal killed. A
//! second signal before the run has stopped ends the process at once.

use std::sync::atomic::{AtomicI32, Ordering};

/// The signal that asked the run to stop (0: none).
static REQUESTED: AtomicI32 = AtomicI32::new(0);

/// A stop a signal asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Interruption {
    pub signal: i32,
}

impl Interruption {
    /// The exit status a shell gives a process this signal killed.
    pub fn exit_status(self) -> u8 {
        u8::try_from(128 + self.signal).unwrap_or(u8::MAX)
    }

    /// The signal's name ("SIGINT").
    pub fn name(self) -> &'static str {
        match self.signal {
            2 => "SIGINT",
            15 => "SIGTERM",
            _ => "a signal",
        }
    }
}

/// The stop a signal asked for, if one has.
#[inline]
pub fn requested() -> Option<Interruption> {
    match REQUESTED.load(Ordering::Relaxed) {
        0 => None,
        signal => Some(Interruption { signal }),
    }
}

/// Ask for a stop as a signal would (the tests' way to interrupt a run in process).
pub fn request(signal: i32) {
    REQUESTED.store(signal, Ordering::Relaxed);
}

#[cfg(unix)]
extern "C" fn record(signal: libc::c_int) {
    if REQUESTED.swap(signal, Ordering::Relaxed) != 0 {
        // SAFETY: _exit is async-signal-safe; the process ends here, on the second signal.
        unsafe { libc::_exit(128 + signal) };
    }
}

/// Route SIGINT and SIGTERM to [`requested`] from now on.
pub fn install() {
    #[cfg(unix)]
    for signal in [libc::SIGINT, libc::SIGTERM] {
        let handler = record as extern "C" fn(libc::c_int) as libc::sighandler_t;
        // SAFETY: the handler only touches an atomic and calls _exit, both async-signal-safe;
        // `signal` is a valid signal number.
        unsafe { libc::signal(signal, handler) };
    }
}
