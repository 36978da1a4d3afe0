//! Logging through the importer's `fmi2CallbackLogger`.
//!
//! Errors, fatal errors and warnings are always reported: a refusal without a reason is useless.
//! Events and calls are reported when debug logging is on for their category.

use std::ffi::CString;

use crate::refusal::{CallResult, Refusal};
use crate::types::{self, CallbackLogger, ComponentEnvironment, Status};

/// The log categories declared in every modelDescription (see `model_api::LOG_CATEGORIES`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events,
    StatusWarning,
    StatusError,
    StatusFatal,
    Calls,
}

impl Category {
    const ALL: [Category; 5] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusError,
        Category::StatusFatal,
        Category::Calls,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::Calls => "logCalls",
        }
    }

    fn c_name(self) -> &'static std::ffi::CStr {
        match self {
            Category::Events => c"logEvents",
            Category::StatusWarning => c"logStatusWarning",
            Category::StatusError => c"logStatusError",
            Category::StatusFatal => c"logStatusFatal",
            Category::Calls => c"logCalls",
        }
    }

    fn bit(self) -> u8 {
        1 << (self as u8)
    }

    /// The category a refusal with this status is logged under.
    pub fn for_status(status: Status) -> Category {
        match status {
            types::WARNING => Category::StatusWarning,
            types::FATAL => Category::StatusFatal,
            _ => Category::StatusError,
        }
    }
}

/// The importer's logger and what it asked to hear.
#[derive(Debug)]
pub struct Logger {
    callback: CallbackLogger,
    environment: ComponentEnvironment,
    instance_name: CString,
    debug_on: bool,
    enabled: u8,
}

impl Logger {
    pub fn new(
        callback: CallbackLogger,
        environment: ComponentEnvironment,
        instance_name: &str,
        debug_on: bool,
    ) -> Self {
        Self {
            callback,
            environment,
            instance_name: to_c_string(instance_name),
            debug_on,
            enabled: u8::MAX,
        }
    }

    pub fn instance_name(&self) -> String {
        self.instance_name.to_string_lossy().into_owned()
    }

    /// `fmi2SetDebugLogging`: no categories means all of them.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult {
        let mut enabled = 0u8;
        for name in categories {
            match Category::ALL.iter().find(|c| c.name() == *name) {
                Some(c) => enabled |= c.bit(),
                None => {
                    let known: Vec<_> = Category::ALL.iter().map(|c| c.name()).collect();
                    return Err(Refusal::error(format!(
                        "unknown log category {name:?}; the categories are {}",
                        known.join(", ")
                    )));
                }
            }
        }
        self.debug_on = on;
        self.enabled = if categories.is_empty() {
            u8::MAX
        } else {
            enabled
        };
        Ok(())
    }

    pub fn wants(&self, category: Category) -> bool {
        match category {
            Category::StatusError | Category::StatusFatal | Category::StatusWarning => true,
            Category::Events | Category::Calls => {
                self.debug_on && self.enabled & category.bit() != 0
            }
        }
    }

    pub fn log(&self, status: Status, category: Category, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        if !self.wants(category) {
            return;
        }
        let message = to_c_string(message);
        // SAFETY: the callback comes from the importer's fmi2CallbackFunctions, which the
        // standard requires to stay valid for the instance's life; every pointer passed is a
        // NUL-terminated string alive for the duration of the call, and the format "%s" takes
        // exactly the one argument given.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.c_name().as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// A C string of the text with any interior NUL replaced, so that nothing is lost silently.
pub fn to_c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}
