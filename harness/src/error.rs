//! Errors of the master, each naming what was wrong and where.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    #[error("{}: {message}", path.display())]
    Scenario { path: PathBuf, message: String },

    #[error("{}: {message}", path.display())]
    Fmu { path: PathBuf, message: String },

    #[error("{instance}: no variable named {name:?}{hint}")]
    UnknownVariable {
        instance: String,
        name: String,
        hint: String,
    },

    #[error("{instance}.{name}: {message}")]
    InvalidValue {
        instance: String,
        name: String,
        message: String,
    },

    /// A call refused while the FMU initializes: its parameters (set by the scenario) are what
    /// it refused.
    #[error("{instance}: initialization refused ({function} in initialization mode){}", log_suffix(.log))]
    Initialization {
        instance: String,
        function: &'static str,
        log: Vec<String>,
    },

    #[error("{instance}: {function} failed at t = {time_s} s with {status}{}", log_suffix(.log))]
    Call {
        instance: String,
        function: &'static str,
        time_s: f64,
        status: String,
        log: Vec<String>,
    },

    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("{0}")]
    Invalid(String),
}

fn log_suffix(log: &[String]) -> String {
    if log.is_empty() {
        String::new()
    } else {
        format!(": {}", log.join("; "))
    }
}

impl HarnessError {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        HarnessError::Io {
            path: path.into(),
            source,
        }
    }
}

pub type Result<T, E = HarnessError> = std::result::Result<T, E>;
