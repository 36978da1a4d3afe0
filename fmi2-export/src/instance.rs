//! One FMU instance: the FMI 2.0 Co-Simulation state machine around a [`Model`], in safe Rust.
//!
//! Every refusal is a [`Refusal`] with the status to return and a reason to log. A call that is
//! refused has no effect, so the instance stays usable; a model failure inside `doStep` puts the
//! instance in the error state, as the standard prescribes.

use std::ffi::CString;

use model_api::{Access, BaseType, Causality, Model, ModelEnv, Variability, Variable};
use serde::{Deserialize, Serialize};

use crate::logger::{Category, Logger};
use crate::types::{self, Status};

/// The states of the FMI 2.0 CS state machine that a synchronous slave can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl Phase {
    const fn bit(self) -> u16 {
        1 << (self as u16)
    }

    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepFailed => "stepFailed",
            Phase::StepCanceled => "stepCanceled",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
        }
    }
}

/// A set of phases in which a function may be called (the standard's table, per function).
#[derive(Debug, Clone, Copy)]
pub struct Allowed(u16);

const fn set(phases: &[Phase]) -> Allowed {
    let mut bits = 0;
    let mut i = 0;
    while i < phases.len() {
        bits |= phases[i].bit();
        i += 1;
    }
    Allowed(bits)
}

use Phase::*;

/// Every state but fatal: free, reset, logging, FMU state handling.
pub const ANY_BUT_FATAL: Allowed = set(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
pub const SETUP: Allowed = set(&[Instantiated]);
pub const EXIT_INIT: Allowed = set(&[InitializationMode]);
pub const TERMINATE: Allowed = set(&[StepComplete, StepFailed]);
pub const GET: Allowed = set(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
pub const SET: Allowed = set(&[Instantiated, InitializationMode, StepComplete]);
pub const DO_STEP: Allowed = set(&[StepComplete]);
pub const STATUS: Allowed = set(&[StepComplete, StepFailed, StepCanceled, Terminated]);
pub const DERIVATIVES_IN: Allowed = set(&[Instantiated, InitializationMode, StepComplete]);
pub const DERIVATIVES_OUT: Allowed =
    set(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);

pub use crate::refusal::{CallResult, Refusal};

/// Simulation time kept as anchor + n * h, so that it does not drift over 10^8 steps for a
/// master that sends n * h; it follows a master whose times differ from that (one that
/// accumulates t += h) by re-anchoring at the master's time, as does a change of step size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    pub start_s: f64,
    pub stop_s: Option<f64>,
    anchor_s: f64,
    step_s: f64,
    steps: u64,
}

impl Clock {
    pub(crate) fn new(start_s: f64, stop_s: Option<f64>) -> Self {
        Self {
            start_s,
            stop_s,
            anchor_s: start_s,
            step_s: 0.0,
            steps: 0,
        }
    }

    pub fn now(&self) -> f64 {
        self.anchor_s + self.steps as f64 * self.step_s
    }

    /// After a step of `step_s` from the master's time `current_s`: the clock reads
    /// `current_s + step_s` (exactly anchor + n * h while the master's times are those).
    pub(crate) fn advance_from(&mut self, current_s: f64, step_s: f64) {
        if step_s != self.step_s || current_s != self.now() {
            self.anchor_s = current_s;
            self.steps = 0;
            self.step_s = step_s;
        }
        self.steps += 1;
    }

    /// Whether a doStep from the master's `current_s` continues this clock: within half a
    /// step of its time. A master that accumulates t += h drifts from n * h (by 1.4e-4 s over
    /// 1.3e8 steps of 1 ms; started at 65 536 s, by 1e-6 s within 3e5 steps) and is followed;
    /// one that is off by half a step or more (a skipped or repeated step) is refused.
    pub fn continues_at(&self, current_s: f64, step_s: f64) -> bool {
        current_s.is_finite() && (current_s - self.now()).abs() < 0.5 * step_s
    }

    /// Whether a step of `step_s` from `current_s` would pass the stop time (by more than a
    /// thousandth of a step, and the rounding a t += h master accumulates: 1e-8 of the time).
    pub fn passes_stop(&self, current_s: f64, step_s: f64) -> Option<f64> {
        self.stop_s
            .filter(|&stop| current_s + step_s > stop + 1e-3 * step_s + 1e-8 * stop.abs())
    }
}

/// What an FMU state (fmi2FMUstate) holds: everything needed to continue bit-identically.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot<M> {
    pub model: M,
    pub phase: Phase,
    pub clock: Clock,
    pub outputs_stale: bool,
}

/// One instance of model `M` behind the C API.
pub struct Instance<M: Model> {
    pub(crate) logger: Logger,
    pub(crate) phase: Phase,
    pub(crate) model: M,
    env: ModelEnv,
    pub(crate) clock: Clock,
    outputs_stale: bool,
    /// Strings handed out by the last fmi2GetString; valid until the next call.
    string_buffer: Vec<CString>,
    pub(crate) guid: String,
    /// Positions of the real inputs in the table, checked for finite values before a step.
    real_inputs: Vec<usize>,
    /// Whether an input may hold a value that is not finite: false only while every real
    /// input was last set through [`Instance::set_real`]'s fast path with a finite value
    /// (then the step need not look at them again).
    inputs_unchecked: bool,
}

impl<M: Model> std::fmt::Debug for Instance<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("model", &M::info().model_identifier)
            .field("phase", &self.phase)
            .field("time", &self.clock.now())
            .finish()
    }
}

fn variable<M: Model>(vr: u32) -> CallResult<&'static Variable<M>> {
    M::variables()
        .get(vr as usize)
        .ok_or_else(|| Refusal::error(format!("unknown value reference {vr}")))
}

/// Why `vr` cannot be read as a `expected` ([`Instance::read`]'s refusal).
#[cold]
#[inline(never)]
fn unreadable<M: Model>(vr: u32, expected: BaseType) -> Refusal {
    match variable::<M>(vr).and_then(|v| check_type(v, vr, expected)) {
        Err(refusal) => refusal,
        Ok(()) => Refusal::error(format!(
            "value reference {vr} cannot be read as a {expected:?}"
        )),
    }
}

fn check_type<M>(v: &Variable<M>, vr: u32, expected: BaseType) -> CallResult {
    let actual = v.access.base_type();
    if actual == expected {
        Ok(())
    } else {
        Err(Refusal::error(format!(
            "value reference {vr} ({}) is a {actual:?}, not a {expected:?}",
            v.name
        )))
    }
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, env: ModelEnv, guid: String) -> Self {
        Self {
            logger,
            phase: Phase::Instantiated,
            model: M::new(&env),
            env,
            clock: Clock::new(0.0, None),
            outputs_stale: true,
            string_buffer: Vec::new(),
            guid,
            real_inputs: M::variables()
                .iter()
                .enumerate()
                .filter(|(_, v)| {
                    v.causality == Causality::Input && v.access.base_type() == BaseType::Real
                })
                .map(|(i, _)| i)
                .collect(),
            inputs_unchecked: true,
        }
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    pub fn time(&self) -> f64 {
        self.clock.now()
    }

    /// Refuse a call made in a state where the standard does not allow it.
    pub fn require(&self, allowed: Allowed) -> CallResult {
        if self.phase == Phase::Fatal {
            return Err(Refusal::error(
                "the instance is in the fatal state; only fmi2FreeInstance may be called",
            ));
        }
        if allowed.0 & self.phase.bit() == 0 {
            return Err(Refusal::error(format!(
                "may not be called in state {}",
                self.phase.name()
            )));
        }
        Ok(())
    }

    pub fn log(&self, status: Status, category: Category, message: &str) {
        self.logger.log(status, category, message);
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult {
        self.logger.set_debug_logging(on, categories)
    }

    pub fn setup_experiment(&mut self, start_s: f64, stop_s: Option<f64>) -> CallResult {
        if !start_s.is_finite() {
            return Err(Refusal::error(format!("startTime {start_s} is not finite")));
        }
        if let Some(stop) = stop_s
            && !(stop.is_finite() && stop > start_s)
        {
            return Err(Refusal::error(format!(
                "stopTime {stop} must be finite and greater than startTime {start_s}"
            )));
        }
        self.clock = Clock::new(start_s, stop_s);
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.phase = Phase::InitializationMode;
        self.outputs_stale = true;
        self.logger
            .log(types::OK, Category::Events, "entered initialization mode");
        Ok(())
    }

    /// Check every parameter against its bounds, then let the model compute its initial state.
    fn initialize_model(&mut self) -> CallResult {
        for v in M::variables() {
            if !matches!(v.causality, Causality::Parameter) {
                continue;
            }
            match v.access {
                Access::Real { get, .. } => v.check_real(get(&self.model))?,
                Access::Integer { get, .. } => v.check_integer(get(&self.model))?,
                _ => {}
            }
        }
        self.model.initialize(self.clock.start_s)?;
        self.model.update_outputs(self.clock.now());
        self.outputs_stale = false;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.initialize_model()?;
        self.phase = Phase::StepComplete;
        self.logger.log(
            types::OK,
            Category::Events,
            &format!("initialized at t = {} s", self.clock.start_s),
        );
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.phase = Phase::Terminated;
        Ok(())
    }

    pub fn reset(&mut self) -> CallResult {
        self.model = M::new(&self.env);
        self.inputs_unchecked = true;
        self.clock = Clock::new(0.0, None);
        self.phase = Phase::Instantiated;
        self.outputs_stale = true;
        self.logger.log(types::OK, Category::Events, "reset");
        Ok(())
    }

    /// Bring lazily computed outputs up to date before a get.
    fn refresh_outputs(&mut self) -> CallResult {
        if !self.outputs_stale {
            return Ok(());
        }
        match self.phase {
            // In initialization mode the outputs follow from the parameters set so far.
            Phase::InitializationMode => self.initialize_model(),
            Phase::StepComplete | Phase::StepFailed => {
                self.model.update_outputs(self.clock.now());
                self.outputs_stale = false;
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// The values of `vrs`, each by `get` from its variable: every reference is checked first
    /// (a refused call reads nothing), and the accepted call is two short loops, its errors
    /// built out of line.
    fn read<T>(
        &mut self,
        vrs: &[u32],
        values: &mut [T],
        base: BaseType,
        get: impl Fn(&Variable<M>, &M) -> Option<T>,
    ) -> CallResult {
        let variables = M::variables();
        let readable = |vr: u32| {
            variables
                .get(vr as usize)
                .is_some_and(|v| v.access.base_type() == base)
        };
        if let Some(&vr) = vrs.iter().find(|&&vr| !readable(vr)) {
            return Err(unreadable::<M>(vr, base));
        }
        self.refresh_outputs()?;
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            if let Some(x) = variables.get(vr as usize).and_then(|v| get(v, &self.model)) {
                *value = x;
            }
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> CallResult {
        self.read(vrs, values, BaseType::Real, |v, m| match v.access {
            Access::Real { get, .. } => Some(get(m)),
            _ => None,
        })
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.read(vrs, values, BaseType::Integer, |v, m| match v.access {
            Access::Integer { get, .. } => Some(get(m)),
            _ => None,
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.read(vrs, values, BaseType::Boolean, |v, m| match v.access {
            Access::Boolean { get, .. } => Some(i32::from(get(m))),
            _ => None,
        })
    }

    /// Strings are copied into a buffer owned by the instance and valid until the next call.
    pub fn get_string(&mut self, vrs: &[u32]) -> CallResult<&[CString]> {
        for &vr in vrs {
            check_type(variable::<M>(vr)?, vr, BaseType::String)?;
        }
        self.refresh_outputs()?;
        self.string_buffer.clear();
        for &vr in vrs {
            if let Access::String { get, .. } = variable::<M>(vr)?.access {
                let text = get(&self.model).replace('\0', " ");
                self.string_buffer
                    .push(CString::new(text).map_err(|e| Refusal::error(e.to_string()))?);
            }
        }
        Ok(&self.string_buffer)
    }

    /// Whether the environment may set this variable now (the standard's rules per state).
    fn check_settable(&self, v: &Variable<M>, vr: u32) -> CallResult {
        let name = v.name;
        if v.variability == Variability::Constant || !v.access.is_settable() {
            return Err(Refusal::error(format!(
                "{name} (value reference {vr}) is a {} {}; it cannot be set",
                variability_name(v.variability),
                causality_name(v.causality)
            )));
        }
        let allowed = match self.phase {
            Phase::Instantiated | Phase::InitializationMode => v.has_start(),
            Phase::StepComplete => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter
                        && v.variability == Variability::Tunable)
            }
            _ => false,
        };
        if allowed {
            Ok(())
        } else {
            Err(Refusal::error(format!(
                "{name} (value reference {vr}) is a {} {} and may not be set in state {}",
                variability_name(v.variability),
                causality_name(v.causality),
                self.phase.name()
            )))
        }
    }

    /// Validate every element first, then apply: a refused call changes nothing.
    fn write<T: Copy>(
        &mut self,
        vrs: &[u32],
        values: &[T],
        base: BaseType,
        check: impl Fn(&Variable<M>, T) -> CallResult,
        apply: impl Fn(&Variable<M>, &mut M, T),
    ) -> CallResult {
        let after_init = self.phase == Phase::StepComplete;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = variable::<M>(vr)?;
            check_type(v, vr, base)?;
            self.check_settable(v, vr)?;
            // Tunable parameters changed during the run are checked now: no later
            // initialization will look at them.
            if after_init && v.causality == Causality::Parameter {
                check(v, value)?;
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            apply(variable::<M>(vr)?, &mut self.model, value);
        }
        self.outputs_stale = true;
        self.inputs_unchecked = true;
        Ok(())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        // The call of every coupled step: finite values of real inputs between steps. One
        // look per element, what the general path would check for them, then the values;
        // anything else (parameters, other states, NaN) takes the general path.
        if self.phase == Phase::StepComplete {
            let variables = M::variables();
            let fast = vrs.iter().zip(values).all(|(&vr, x)| {
                x.is_finite()
                    && variables.get(vr as usize).is_some_and(|v| {
                        v.causality == Causality::Input
                            && v.variability != Variability::Constant
                            && v.access.base_type() == BaseType::Real
                            && v.access.is_settable()
                    })
            });
            if fast {
                for (&vr, &x) in vrs.iter().zip(values) {
                    if let Some(Access::Real { set: Some(set), .. }) =
                        variables.get(vr as usize).map(|v| &v.access)
                    {
                        set(&mut self.model, x);
                    }
                }
                self.outputs_stale = true;
                return Ok(());
            }
        }
        self.write(
            vrs,
            values,
            BaseType::Real,
            |v, x| Ok(v.check_real(x)?),
            |v, m, x| {
                if let Access::Real { set: Some(set), .. } = v.access {
                    set(m, x);
                }
            },
        )
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.write(
            vrs,
            values,
            BaseType::Integer,
            |v, x| Ok(v.check_integer(x)?),
            |v, m, x| {
                if let Access::Integer { set: Some(set), .. } = v.access {
                    set(m, x);
                }
            },
        )
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.write(
            vrs,
            values,
            BaseType::Boolean,
            |_, _| Ok(()),
            |v, m, x| {
                if let Access::Boolean { set: Some(set), .. } = v.access {
                    set(m, x != types::FMI2_FALSE);
                }
            },
        )
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> CallResult {
        self.write(
            vrs,
            values,
            BaseType::String,
            |_, _| Ok(()),
            |v, m, x| {
                if let Access::String { set: Some(set), .. } = v.access {
                    set(m, x);
                }
            },
        )
    }

    pub fn do_step(&mut self, current_s: f64, step_s: f64) -> CallResult {
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(Refusal::error(format!(
                "communicationStepSize {step_s} must be a positive finite number"
            )));
        }
        let now = self.clock.now();
        if !self.clock.continues_at(current_s, step_s) {
            return Err(Refusal::error(format!(
                "currentCommunicationPoint {current_s} s is not the instance's time {now} s (half a step of {step_s} s is allowed)"
            )));
        }
        if let Some(stop) = self.clock.passes_stop(current_s, step_s) {
            return Err(Refusal::error(format!(
                "a step of {step_s} s from {current_s} s would pass the stop time {stop} s"
            )));
        }
        if let Some(problem) = self.model.step_problem(step_s) {
            return Err(Refusal::error(format!(
                "communicationStepSize {step_s} s: {problem}; the step was not taken"
            )));
        }
        if self.inputs_unchecked {
            let variables = M::variables();
            for v in self.real_inputs.iter().filter_map(|&i| variables.get(i)) {
                if let Access::Real { get, .. } = v.access {
                    let x = get(&self.model);
                    if !x.is_finite() {
                        return Err(Refusal::error(format!(
                            "input {} is {x} at t = {current_s} s; the step was not taken",
                            v.name
                        )));
                    }
                }
            }
            if let Some(problem) = self.model.input_problem() {
                return Err(Refusal::error(format!(
                    "at t = {current_s} s: {problem}; the step was not taken"
                )));
            }
            self.inputs_unchecked = false;
        }
        self.refresh_outputs()?;
        if let Err(e) = self.model.do_step(current_s, step_s) {
            self.phase = Phase::Error;
            return Err(e.into());
        }
        self.clock.advance_from(current_s, step_s);
        self.outputs_stale = true;
        if self.logger.wants(Category::Events) {
            let (logger, time) = (&self.logger, self.clock.now());
            self.model.drain_events(&mut |message| {
                logger.log(
                    crate::types::OK,
                    Category::Events,
                    &format!("t = {time} s: {message}"),
                );
            });
        } else {
            self.model.drain_events(&mut |_| {});
        }
        Ok(())
    }

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            phase: self.phase,
            clock: self.clock,
            outputs_stale: self.outputs_stale,
        }
    }

    pub fn restore(&mut self, snapshot: &Snapshot<M>) {
        self.inputs_unchecked = true;
        self.model = snapshot.model.clone();
        self.phase = snapshot.phase;
        self.clock = snapshot.clock;
        self.outputs_stale = snapshot.outputs_stale;
    }
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculated parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local variable",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}
