//! The C types of the FMI 2.0 API (fmi2TypesPlatform.h, fmi2FunctionTypes.h), for the default
//! platform. A test checks every exported function against the official bindings.

use std::ffi::{c_char, c_int, c_uint, c_void};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuState = *mut c_void;
pub type ValueReference = c_uint;
pub type Real = f64;
pub type Integer = c_int;
pub type Boolean = c_int;
pub type Char = c_char;
pub type FmiString = *const Char;
pub type Byte = c_char;
pub type Status = c_uint;
pub type FmuType = c_uint;
pub type StatusKind = c_uint;

pub const FMI2_TRUE: Boolean = 1;
pub const FMI2_FALSE: Boolean = 0;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;

pub const MODEL_EXCHANGE: FmuType = 0;
pub const CO_SIMULATION: FmuType = 1;

pub const DO_STEP_STATUS: StatusKind = 0;
pub const PENDING_STATUS: StatusKind = 1;
pub const LAST_SUCCESSFUL_TIME: StatusKind = 2;
pub const TERMINATED: StatusKind = 3;

/// `fmi2CallbackLogger`: variadic; this layer always passes the message as `"%s"` plus one
/// argument, so a '%' in a message is harmless.
pub type CallbackLogger = Option<
    unsafe extern "C" fn(
        component_environment: ComponentEnvironment,
        instance_name: FmiString,
        status: Status,
        category: FmiString,
        message: FmiString,
        ...
    ),
>;

pub type CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
pub type CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type StepFinished =
    Option<unsafe extern "C" fn(component_environment: ComponentEnvironment, status: Status)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: CallbackLogger,
    pub allocate_memory: CallbackAllocateMemory,
    pub free_memory: CallbackFreeMemory,
    pub step_finished: StepFinished,
    pub component_environment: ComponentEnvironment,
}
