//! The contract between a pure-Rust simulation model and the FMI layer.
//!
//! A model declares its variables once, in a table of [`Variable`]s that carry the name, the
//! unit, the bounds and the accessors. The FMI export layer serves `fmi2Get*`/`fmi2Set*` from that
//! table and the modelDescription generator writes the XML from it, so the two cannot disagree.
//! Value references are the positions in the table: they are never written by hand.

use std::path::PathBuf;

use serde::{Deserialize, Serialize, de::DeserializeOwned};

pub mod machine;
pub mod units;

pub use machine::{MACHINE_TYPE_PORT, MachineType};

/// FMI 2.0 causality of a variable (written in modelDescription.xml as the standard spells it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// FMI 2.0 variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    /// The name modelDescription.xml uses.
    pub const fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    /// The name modelDescription.xml uses.
    pub const fn name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Initial {
    /// The name modelDescription.xml uses.
    pub const fn name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// The FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

/// Typed accessors of one variable. `set` is `None` for variables the environment may not set.
pub enum Access<M> {
    Real {
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    },
    Integer {
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
    Boolean {
        get: fn(&M) -> bool,
        set: Option<fn(&mut M, bool)>,
    },
    String {
        get: fn(&M) -> &str,
        set: Option<fn(&mut M, &str)>,
    },
}

impl<M> std::fmt::Debug for Access<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Access::Real { set, .. } => write!(f, "Real(settable={})", set.is_some()),
            Access::Integer { set, .. } => write!(f, "Integer(settable={})", set.is_some()),
            Access::Boolean { set, .. } => write!(f, "Boolean(settable={})", set.is_some()),
            Access::String { set, .. } => write!(f, "String(settable={})", set.is_some()),
        }
    }
}

impl<M> Access<M> {
    pub const fn base_type(&self) -> BaseType {
        match self {
            Access::Real { .. } => BaseType::Real,
            Access::Integer { .. } => BaseType::Integer,
            Access::Boolean { .. } => BaseType::Boolean,
            Access::String { .. } => BaseType::String,
        }
    }

    pub const fn is_settable(&self) -> bool {
        match self {
            Access::Real { set, .. } => set.is_some(),
            Access::Integer { set, .. } => set.is_some(),
            Access::Boolean { set, .. } => set.is_some(),
            Access::String { set, .. } => set.is_some(),
        }
    }
}

/// One entry of a model's variable table.
#[derive(Debug)]
pub struct Variable<M> {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// `min` is exclusive: the value must be strictly greater (masses, stiffness, time constants).
    pub min_exclusive: bool,
    /// For outputs: the names of the inputs this output depends on directly (feedthrough).
    pub depends_on: &'static [&'static str],
    pub access: Access<M>,
}

impl<M> Variable<M> {
    /// A fixed real parameter; its start value is the model's default (what `Model::new`
    /// holds), declared once there.
    pub const fn parameter(
        name: &'static str,
        unit: &'static str,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Self::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Access::Real {
                get,
                set: Some(set),
            },
        )
        .unit(unit)
    }

    /// A fixed integer parameter (selectors such as the actuator type).
    pub const fn integer_parameter(
        name: &'static str,
        get: fn(&M) -> i32,
        set: fn(&mut M, i32),
    ) -> Self {
        Self::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Access::Integer {
                get,
                set: Some(set),
            },
        )
    }

    /// A fixed boolean parameter (switches).
    pub const fn boolean_parameter(
        name: &'static str,
        get: fn(&M) -> bool,
        set: fn(&mut M, bool),
    ) -> Self {
        Self::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Access::Boolean {
                get,
                set: Some(set),
            },
        )
    }

    /// A fixed string parameter (file paths).
    pub const fn string_parameter(
        name: &'static str,
        get: fn(&M) -> &str,
        set: fn(&mut M, &str),
    ) -> Self {
        Self::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            Access::String {
                get,
                set: Some(set),
            },
        )
    }

    /// A continuous real input; its start value is the model's default.
    pub const fn input(
        name: &'static str,
        unit: &'static str,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Self::base(
            name,
            Causality::Input,
            Variability::Continuous,
            Access::Real {
                get,
                set: Some(set),
            },
        )
        .unit(unit)
    }

    /// A continuous real output (initial = calculated).
    pub const fn output(name: &'static str, unit: &'static str, get: fn(&M) -> f64) -> Self {
        Self::base(
            name,
            Causality::Output,
            Variability::Continuous,
            Access::Real { get, set: None },
        )
        .unit(unit)
    }

    /// A calculated parameter: fixed after initialization, computed from the parameters.
    pub const fn calculated_parameter(
        name: &'static str,
        unit: &'static str,
        get: fn(&M) -> f64,
    ) -> Self {
        Self::base(
            name,
            Causality::CalculatedParameter,
            Variability::Fixed,
            Access::Real { get, set: None },
        )
        .unit(unit)
    }

    /// A discrete integer output (counters).
    pub const fn integer_output(name: &'static str, get: fn(&M) -> i32) -> Self {
        Self::base(
            name,
            Causality::Output,
            Variability::Discrete,
            Access::Integer { get, set: None },
        )
    }

    /// A discrete integer input (codes another FMU declares, such as the machine type).
    pub const fn integer_input(
        name: &'static str,
        get: fn(&M) -> i32,
        set: fn(&mut M, i32),
    ) -> Self {
        let mut v = Self::integer_parameter(name, get, set);
        v.causality = Causality::Input;
        v.variability = Variability::Discrete;
        v
    }

    /// A constant integer output: a fact about the model a master may read from the
    /// modelDescription's start value (the plant's machine type).
    pub const fn integer_constant(name: &'static str, get: fn(&M) -> i32) -> Self {
        Self::base(
            name,
            Causality::Output,
            Variability::Constant,
            Access::Integer { get, set: None },
        )
    }

    /// A discrete boolean output (flags).
    pub const fn boolean_output(name: &'static str, get: fn(&M) -> bool) -> Self {
        Self::base(
            name,
            Causality::Output,
            Variability::Discrete,
            Access::Boolean { get, set: None },
        )
    }

    const fn base(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        access: Access<M>,
    ) -> Self {
        Self {
            name,
            description: "",
            causality,
            variability,
            unit: None,
            min: None,
            max: None,
            min_exclusive: false,
            depends_on: &[],
            access,
        }
    }

    pub const fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = if unit.is_empty() { None } else { Some(unit) };
        self
    }

    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    pub const fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    pub const fn range(self, min: f64, max: f64) -> Self {
        self.min(min).max(max)
    }

    /// The value must be strictly positive: written as min="0", enforced as > 0.
    pub const fn positive(mut self) -> Self {
        self.min = Some(0.0);
        self.min_exclusive = true;
        self
    }

    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    pub const fn local(mut self) -> Self {
        self.causality = Causality::Local;
        self
    }

    pub const fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends_on = inputs;
        self
    }

    /// The FMI `initial` attribute that the standard's table implies for this
    /// causality/variability pair (the default choice where several are allowed).
    pub const fn initial(&self) -> Option<Initial> {
        match (self.causality, self.variability) {
            (Causality::Input, _) => None,
            (Causality::Parameter, _) => Some(Initial::Exact),
            (_, Variability::Constant) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output, _) | (Causality::Local, _) => Some(Initial::Calculated),
        }
    }

    /// Whether a start value is written for this variable (inputs, parameters, constants).
    pub const fn has_start(&self) -> bool {
        !matches!(self.initial(), Some(Initial::Calculated))
    }

    /// Check a real value against this variable's bounds; the error names the variable.
    pub fn check_real(&self, value: f64) -> Result<(), ModelError> {
        let refuse = |reason: String| ModelError::InvalidParameter {
            name: self.name.to_string(),
            reason,
        };
        if !value.is_finite() {
            return Err(refuse(format!("{value} is not a finite number")));
        }
        if let Some(min) = self.min {
            if self.min_exclusive && value <= min {
                return Err(refuse(if min == 0.0 {
                    format!("{value} must be greater than 0: write a positive value")
                } else {
                    format!("{value} must be greater than {min}: write a larger value")
                }));
            }
            if value < min {
                return Err(refuse(format!("{value} is below the minimum {min}")));
            }
        }
        if let Some(max) = self.max
            && value > max
        {
            return Err(refuse(format!("{value} is above the maximum {max}")));
        }
        Ok(())
    }

    /// Check an integer value against this variable's bounds.
    pub fn check_integer(&self, value: i32) -> Result<(), ModelError> {
        self.check_real(f64::from(value))
    }
}

/// FMI DefaultExperiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time_s: f64,
    pub stop_time_s: f64,
    pub step_size_s: f64,
}

impl DefaultExperiment {
    /// Every model's: the paper's Fig. 3 test, 200 load cycles at 1 Hz, at the 1 ms step the
    /// controller is designed for (a master that reads it picks 1 ms).
    pub const FIG3: DefaultExperiment = DefaultExperiment {
        start_time_s: 0.0,
        stop_time_s: 200.0,
        step_size_s: 1e-3,
    };
}

/// Something done once for each of a list of models, generically (the XML writer, the tests
/// and the benches go over every model this way instead of naming each).
pub trait ModelVisitor {
    fn visit<M: Model>(&mut self);
}

/// What the modelDescription says about a model apart from its variables.
#[derive(Debug)]
pub struct ModelInfo {
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub default_experiment: DefaultExperiment,
}

/// Log categories every FMU of this project offers.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Events: initialization, resets, estimator covariance resets",
    ),
    ("logStatusWarning", "Calls that returned fmi2Warning"),
    (
        "logStatusError",
        "Calls that returned fmi2Error, with the reason",
    ),
    (
        "logStatusFatal",
        "Calls that returned fmi2Fatal, with the reason",
    ),
    ("logCalls", "Every FMI call"),
];

/// Where a model finds its environment.
#[derive(Debug, Clone, Default)]
pub struct ModelEnv {
    /// The unpacked `resources/` folder, if the importer gave one.
    pub resource_dir: Option<PathBuf>,
}

/// Why a model refused something. Each variant names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("parameter {name}: {reason}")]
    InvalidParameter { name: String, reason: String },
    #[error("input {name}: {reason}")]
    InvalidInput { name: String, reason: String },
    #[error("file {path}: {reason}")]
    Resource { path: String, reason: String },
    #[error("numerical failure at t = {time_s} s: {reason}")]
    Numerical { time_s: f64, reason: String },
}

/// A pure-Rust co-simulation model: what the FMI layer needs and nothing about FMI.
///
/// Call order, mirrored from FMI 2.0 CS: `new` -> parameter sets -> `initialize` (may be called
/// again while in initialization mode, so it must depend on parameters only) -> repeated
/// (input sets, `update_outputs`, `do_step`).
pub trait Model: Clone + Serialize + DeserializeOwned + 'static {
    /// The model's identity and default experiment.
    fn info() -> &'static ModelInfo;
    /// The variable table; value reference = position.
    fn variables() -> &'static [Variable<Self>];
    /// A model with every variable at its start value.
    fn new(env: &ModelEnv) -> Self;
    /// Validate parameters beyond their bounds and compute the initial state from them.
    fn initialize(&mut self, start_time_s: f64) -> Result<(), ModelError>;
    /// Recompute the outputs at the communication point `time_s` (called lazily after input
    /// sets, and after initialization). The environment keeps the time: a model needs no
    /// clock of its own.
    fn update_outputs(&mut self, _time_s: f64) {}
    /// Why a communication step of `step_s` is more than this model can take (a sampled
    /// controller's loop goes unstable beyond some step), or `None`. The FMI layer refuses
    /// such a step before taking it, with the reason logged.
    fn step_problem(&self, _step_s: f64) -> Option<String> {
        None
    }
    /// Why the inputs as set cannot be stepped with (a connected FMU that declares another
    /// machine than the parameters), or `None`. Asked before a step after inputs changed; the
    /// FMI layer refuses the step with the reason logged.
    fn input_problem(&self) -> Option<String> {
        None
    }
    /// Advance from `time_s` to `time_s + step_s` with the inputs held.
    fn do_step(&mut self, time_s: f64, step_s: f64) -> Result<(), ModelError>;
    /// Hand what happened in the model since the last call (the `logEvents` category: an
    /// estimator's covariance reset, a projection onto its bounds) to `log`, one message each,
    /// and forget it. Called after each step; the FMI layer passes messages on only while the
    /// importer enabled that category.
    fn drain_events(&mut self, _log: &mut dyn FnMut(&str)) {}
}

/// floor(x) as an integer, without a call into libm (x86-64 without SSE4.1 has no floor
/// instruction, and the models take a floor at every step). Exact for |x| < 2^63.
pub fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dummy {
        mass_kg: f64,
    }

    type V = Variable<Dummy>;

    fn mass() -> V {
        V::parameter("M", "kg", |m| m.mass_kg, |m, v| m.mass_kg = v).positive()
    }

    #[test]
    fn floor_i64_is_floor() {
        for x in [
            -2.5,
            -1.0,
            -0.5,
            -0.0,
            0.0,
            0.3,
            1.0,
            1.999_999,
            7.0,
            1e15 + 0.5,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
    }

    #[test]
    fn positive_bound_is_exclusive() {
        let v = mass();
        assert!(v.check_real(1e-9).is_ok());
        let err = v.check_real(0.0).unwrap_err();
        assert!(err.to_string().contains("parameter M"), "{err}");
        assert!(v.check_real(f64::NAN).is_err());
        assert!(v.check_real(-1.0).is_err());
    }

    #[test]
    fn initial_follows_causality() {
        let p = mass();
        assert_eq!(p.initial(), Some(Initial::Exact));
        assert!(p.has_start());
        let o = V::output("y", "N", |m| m.mass_kg);
        assert_eq!(o.initial(), Some(Initial::Calculated));
        assert!(!o.has_start());
        let i = V::input("u", "V", |m| m.mass_kg, |m, v| m.mass_kg = v);
        assert_eq!(i.initial(), None);
        assert!(i.has_start());
    }
}
