//! What a refused FMI call returns: the status and the reason to log. A module of its own,
//! below both the instance and the logger, which each refuse calls.

use model_api::ModelError;

use crate::types::{self, Status};

/// Why a call was refused: the status to return and the reason to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    pub status: Status,
    pub message: String,
}

impl Refusal {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: types::ERROR,
            message: message.into(),
        }
    }
}

impl From<ModelError> for Refusal {
    fn from(e: ModelError) -> Self {
        Refusal::error(e.to_string())
    }
}

pub type CallResult<T = ()> = Result<T, Refusal>;
