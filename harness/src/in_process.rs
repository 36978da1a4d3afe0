//! A slave run in-process: a model behind the same FMI 2.0 state machine the FMUs export
//! (`fmi2-export`'s `Instance`), called directly — no shared library, no C ABI — through the
//! [`Slave`] interface the master uses for FMUs. The seam for the master's unit tests (no
//! packaged FMU needed) and for benchmarks that run the master's own code in-process.
//!
//! Behind the `in-process` feature: the harness itself knows FMUs only through
//! modelDescription and the FMI API.

use fmi2_export::instance::{Instance, Refusal};
use fmi2_export::logger::Logger;
use model_api::{Model, ModelEnv};
use model_description::{ModelDescription, generate_xml};

use crate::error::{HarnessError, Result};
use crate::fmi2;
use crate::slave::Slave;

/// One model instance in this process.
pub struct InProcessSlave<M: Model> {
    name: String,
    description: ModelDescription,
    guid: String,
    instance: Instance<M>,
    time_s: f64,
    initializing: bool,
}

impl<M: Model> std::fmt::Debug for InProcessSlave<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InProcessSlave")
            .field("name", &self.name)
            .field("model", &M::info().model_identifier)
            .finish_non_exhaustive()
    }
}

impl<M: Model> InProcessSlave<M> {
    /// A new instance named `name`, its modelDescription generated from the model's table (as
    /// the committed one is), `resource_dir` standing in for the FMU's resources folder.
    pub fn new(name: &str, resource_dir: Option<std::path::PathBuf>) -> Result<Self> {
        let invalid = |e: model_description::DescriptionError| HarnessError::Description {
            model: M::info().model_identifier.to_string(),
            message: e.to_string(),
        };
        let xml = generate_xml::<M>().map_err(invalid)?;
        let description = ModelDescription::parse(&xml).map_err(invalid)?;
        let guid = description.guid.clone();
        let logger = Logger::new(None, std::ptr::null_mut(), name, false);
        Ok(Self {
            name: name.to_string(),
            instance: Instance::new(logger, ModelEnv { resource_dir }, guid.clone()),
            description,
            guid,
            time_s: 0.0,
            initializing: false,
        })
    }

    /// The model, to look at its state in a test.
    pub fn model(&self) -> &M {
        self.instance.model()
    }

    fn check<T>(
        &self,
        function: &'static str,
        result: std::result::Result<T, Refusal>,
    ) -> Result<T> {
        result.map_err(|Refusal { status, message }| {
            if self.initializing {
                HarnessError::Initialization {
                    instance: self.name.clone(),
                    function,
                    log: vec![message],
                }
            } else {
                HarnessError::Call {
                    instance: self.name.clone(),
                    function,
                    time_s: self.time_s,
                    status: fmi2::status_name(status).to_string(),
                    log: vec![message],
                }
            }
        })
    }

    fn lengths(&self, function: &'static str, vrs: usize, values: usize) -> Result<()> {
        crate::slave::matching_lengths(&self.name, function, vrs, values)
    }
}

impl<M: Model> Slave for InProcessSlave<M> {
    fn instance_name(&self) -> &str {
        &self.name
    }

    fn description(&self) -> &ModelDescription {
        &self.description
    }

    fn setup_experiment(&mut self, start_s: f64, stop_s: Option<f64>) -> Result<()> {
        self.time_s = start_s;
        let r = self.instance.setup_experiment(start_s, stop_s);
        self.check("fmi2SetupExperiment", r)
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        let r = self.instance.enter_initialization_mode();
        self.initializing = true;
        self.check("fmi2EnterInitializationMode", r)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        let r = self.instance.exit_initialization_mode();
        let checked = self.check("fmi2ExitInitializationMode", r);
        self.initializing = false;
        checked
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.lengths("fmi2SetReal", vrs.len(), values.len())?;
        let r = self.instance.set_real(vrs, values);
        self.check("fmi2SetReal", r)
    }

    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        self.lengths("fmi2GetReal", vrs.len(), values.len())?;
        let r = self.instance.get_real(vrs, values);
        self.check("fmi2GetReal", r)
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.lengths("fmi2SetInteger", vrs.len(), values.len())?;
        let r = self.instance.set_integer(vrs, values);
        self.check("fmi2SetInteger", r)
    }

    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<()> {
        self.lengths("fmi2GetInteger", vrs.len(), values.len())?;
        let r = self.instance.get_integer(vrs, values);
        self.check("fmi2GetInteger", r)
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        self.lengths("fmi2SetBoolean", vrs.len(), values.len())?;
        let ints: Vec<i32> = values.iter().map(|&b| i32::from(b)).collect();
        let r = self.instance.set_boolean(vrs, &ints);
        self.check("fmi2SetBoolean", r)
    }

    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<()> {
        self.lengths("fmi2GetBoolean", vrs.len(), values.len())?;
        let mut ints = [0i32; 16];
        let mut heap = Vec::new();
        let buffer: &mut [i32] = if vrs.len() <= ints.len() {
            &mut ints[..vrs.len()]
        } else {
            heap.resize(vrs.len(), 0);
            &mut heap
        };
        let r = self.instance.get_boolean(vrs, buffer);
        self.check("fmi2GetBoolean", r)?;
        for (b, &i) in values.iter_mut().zip(buffer.iter()) {
            *b = i != 0;
        }
        Ok(())
    }

    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()> {
        self.lengths("fmi2SetString", vrs.len(), values.len())?;
        let r = self.instance.set_string(vrs, values);
        self.check("fmi2SetString", r)
    }

    fn do_step(&mut self, time_s: f64, step_s: f64) -> Result<()> {
        self.time_s = time_s;
        let r = self.instance.do_step(time_s, step_s);
        self.check("fmi2DoStep", r)?;
        self.time_s = time_s + step_s;
        Ok(())
    }

    fn terminate(&mut self) -> Result<()> {
        let r = self.instance.terminate();
        self.check("fmi2Terminate", r)
    }

    fn reset(&mut self) -> Result<()> {
        self.time_s = 0.0;
        let r = self.instance.reset();
        self.check("fmi2Reset", r)
    }

    fn save_state(&mut self) -> Result<Vec<u8>> {
        let snapshot = self.instance.snapshot();
        let r = fmi2_export::state::serialize(&self.guid, &snapshot);
        self.check("fmi2SerializeFMUstate", r)
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<()> {
        let r = fmi2_export::state::deserialize::<M>(&self.guid, bytes);
        let snapshot = self.check("fmi2DeSerializeFMUstate", r)?;
        self.instance.restore(&snapshot);
        Ok(())
    }
}
