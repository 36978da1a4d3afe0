//! The master's view of one FMU instance: a small [`Slave`] trait, and its implementation over
//! the `fmi` crate's FMI 2.0 importer. Nothing else in the harness touches the importer.

use std::collections::BTreeMap;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::{FmiInstance, FmiStatus};
use model_description::ModelDescription;

use crate::error::{HarnessError, Result};

/// What the co-simulation algorithm needs from an FMU instance.
pub trait Slave {
    fn instance_name(&self) -> &str;
    fn description(&self) -> &ModelDescription;
    fn setup_experiment(&mut self, start_s: f64, stop_s: Option<f64>) -> Result<()>;
    fn enter_initialization_mode(&mut self) -> Result<()>;
    fn exit_initialization_mode(&mut self) -> Result<()>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()>;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()>;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()>;
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<()>;
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()>;
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<()>;
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()>;
    fn do_step(&mut self, time_s: f64, step_s: f64) -> Result<()>;
    fn terminate(&mut self) -> Result<()>;
    /// The FMU state, serialized by the FMU.
    fn save_state(&mut self) -> Result<Vec<u8>>;
    fn restore_state(&mut self, bytes: &[u8]) -> Result<()>;
}

/// Messages the FMUs logged through the importer's logger, kept per instance name, so that a
/// failed call can report the FMU's own reason.
struct LogCapture {
    messages: Mutex<BTreeMap<String, Vec<String>>>,
}

static CAPTURE: LogCapture = LogCapture {
    messages: Mutex::new(BTreeMap::new()),
};

impl log::Log for LogCapture {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::Level::Warn
    }

    fn log(&self, record: &log::Record) {
        // The importer logs FMU messages with the instance name as target.
        if record.module_path() != Some("logger") || !self.enabled(record.metadata()) {
            return;
        }
        if let Ok(mut m) = self.messages.lock() {
            let list = m.entry(record.target().to_string()).or_default();
            if list.len() < 64 {
                list.push(record.args().to_string());
            }
        }
    }

    fn flush(&self) {}
}

/// Route the FMUs' log messages into the capture (once per process; later calls are no-ops).
pub fn install_log_capture() {
    if log::set_logger(&CAPTURE).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
}

/// The messages logged for `instance` since the last call.
pub fn take_messages(instance: &str) -> Vec<String> {
    CAPTURE
        .messages
        .lock()
        .map(|mut m| m.remove(instance).unwrap_or_default())
        .unwrap_or_default()
}

/// An opened .fmu archive: checked structure, our parse of its modelDescription, and the
/// importer's unpacked copy.
pub struct FmuArchive {
    pub path: PathBuf,
    pub description: ModelDescription,
    import: Fmi2Import,
}

impl std::fmt::Debug for FmuArchive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuArchive")
            .field("path", &self.path)
            .finish()
    }
}

fn fmu_error(path: &Path, message: impl Into<String>) -> HarnessError {
    HarnessError::Fmu {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

impl FmuArchive {
    /// Open and check an FMU: a zip with a valid FMI 2.0 Co-Simulation modelDescription.xml
    /// and a binary for this platform.
    pub fn open(path: &Path) -> Result<Self> {
        use std::io::Read;
        let file = std::fs::File::open(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => fmu_error(
                path,
                "FMU file not found (run `harness package` to build the FMUs)",
            ),
            _ => fmu_error(path, format!("cannot open the FMU: {e}")),
        })?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| {
            fmu_error(
                path,
                format!("not an FMU: the file is not a zip archive ({e})"),
            )
        })?;
        let mut xml = String::new();
        zip.by_name("modelDescription.xml")
            .map_err(|_| fmu_error(path, "not an FMU: the archive has no modelDescription.xml"))?
            .read_to_string(&mut xml)
            .map_err(|e| fmu_error(path, format!("modelDescription.xml cannot be read: {e}")))?;
        let description =
            ModelDescription::parse(&xml).map_err(|e| fmu_error(path, e.to_string()))?;
        if description.fmi_version != "2.0" {
            return Err(fmu_error(
                path,
                format!("fmiVersion {} is not 2.0", description.fmi_version),
            ));
        }
        let identifier = description
            .model_identifier()
            .ok_or_else(|| {
                fmu_error(
                    path,
                    "the FMU does not support Co-Simulation (no <CoSimulation> element)",
                )
            })?
            .to_string();
        let binary = format!("binaries/linux64/{identifier}.so");
        if zip.by_name(&binary).is_err() {
            return Err(fmu_error(
                path,
                format!("the archive has no binary {binary} for this platform"),
            ));
        }
        let import: Fmi2Import = fmi::import::from_path(path)
            .map_err(|e| fmu_error(path, format!("cannot import: {e}")))?;
        Ok(Self {
            path: path.to_path_buf(),
            description,
            import,
        })
    }

    /// Instantiate for Co-Simulation under a unique instance name.
    pub fn instantiate(&self, instance_name: &str) -> Result<FmiSlave<'_>> {
        install_log_capture();
        let instance = self
            .import
            .instantiate_cs(instance_name, false, false)
            .map_err(|e| {
                let log = take_messages(instance_name);
                fmu_error(
                    &self.path,
                    if log.is_empty() {
                        format!("fmi2Instantiate failed: {e}")
                    } else {
                        format!("fmi2Instantiate failed: {}", log.join("; "))
                    },
                )
            })?;
        Ok(FmiSlave {
            name: instance_name.to_string(),
            archive: self,
            instance,
            time_s: 0.0,
            state: None,
        })
    }
}

/// fmi2Boolean values for a call: on the stack for the few a master reads per step (the
/// interlocks read one flag at every point), on the heap beyond.
enum BoolBuffer {
    Small([i32; 16], usize),
    Large(Vec<i32>),
}

impl BoolBuffer {
    fn new(n: usize) -> Self {
        if n <= 16 {
            BoolBuffer::Small([0; 16], n)
        } else {
            BoolBuffer::Large(vec![0; n])
        }
    }

    fn as_mut(&mut self) -> &mut [i32] {
        match self {
            BoolBuffer::Small(a, n) => &mut a[..*n],
            BoolBuffer::Large(v) => v,
        }
    }
}

/// One FMU instance behind the `fmi` crate.
pub struct FmiSlave<'a> {
    name: String,
    archive: &'a FmuArchive,
    instance: InstanceCS,
    time_s: f64,
    state: Option<fmi::fmi2::instance::FmuState>,
}

impl std::fmt::Debug for FmiSlave<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmiSlave")
            .field("name", &self.name)
            .field("time_s", &self.time_s)
            .finish()
    }
}

impl FmiSlave<'_> {
    fn check<T>(
        &self,
        function: &'static str,
        result: std::result::Result<T, fmi::fmi2::Fmi2Error>,
    ) -> Result<()> {
        match result {
            Ok(_) => Ok(()),
            Err(e) => Err(HarnessError::Call {
                instance: self.name.clone(),
                function,
                time_s: self.time_s,
                status: format!("{e:?}"),
                log: take_messages(&self.name),
            }),
        }
    }

    fn lengths(&self, function: &'static str, vrs: usize, values: usize) -> Result<()> {
        if vrs == values {
            Ok(())
        } else {
            Err(HarnessError::Invalid(format!(
                "{}: {function} with {vrs} value references but {values} values",
                self.name
            )))
        }
    }
}

impl Slave for FmiSlave<'_> {
    fn instance_name(&self) -> &str {
        &self.name
    }

    fn description(&self) -> &ModelDescription {
        &self.archive.description
    }

    fn setup_experiment(&mut self, start_s: f64, stop_s: Option<f64>) -> Result<()> {
        self.time_s = start_s;
        let r = Common::setup_experiment(&mut self.instance, None, start_s, stop_s);
        self.check("fmi2SetupExperiment", r)
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        let r = Common::enter_initialization_mode(&mut self.instance);
        self.check("fmi2EnterInitializationMode", r)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        let r = Common::exit_initialization_mode(&mut self.instance);
        self.check("fmi2ExitInitializationMode", r)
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
        let mut buffer = BoolBuffer::new(vrs.len());
        for (r, &b) in buffer.as_mut().iter_mut().zip(values) {
            *r = i32::from(b);
        }
        let r = self.instance.set_boolean(vrs, buffer.as_mut());
        self.check("fmi2SetBoolean", r)
    }

    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<()> {
        self.lengths("fmi2GetBoolean", vrs.len(), values.len())?;
        let mut buffer = BoolBuffer::new(vrs.len());
        let r = self.instance.get_boolean(vrs, buffer.as_mut());
        self.check("fmi2GetBoolean", r)?;
        for (b, &r) in values.iter_mut().zip(buffer.as_mut().iter()) {
            *b = r != 0;
        }
        Ok(())
    }

    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()> {
        self.lengths("fmi2SetString", vrs.len(), values.len())?;
        let strings = values
            .iter()
            .map(|s| {
                CString::new(*s).map_err(|_| {
                    HarnessError::Invalid(format!(
                        "{}: a string value contains a NUL byte",
                        self.name
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let r = self.instance.set_string(vrs, &strings);
        self.check("fmi2SetString", r)
    }

    fn do_step(&mut self, time_s: f64, step_s: f64) -> Result<()> {
        self.time_s = time_s;
        let r = self.instance.do_step(time_s, step_s, true);
        self.check("fmi2DoStep", r)?;
        self.time_s = time_s + step_s;
        Ok(())
    }

    fn terminate(&mut self) -> Result<()> {
        let r = FmiInstance::terminate(&mut self.instance);
        self.check("fmi2Terminate", r)
    }

    fn save_state(&mut self) -> Result<Vec<u8>> {
        // One state slot, updated in place: the importer keeps every state it hands out.
        let state = match self.state.take() {
            Some(s) => {
                let status = self.instance.update_fmu_state(&s);
                self.check("fmi2GetFMUstate", status.ok())?;
                s
            }
            None => {
                let r = self.instance.get_fmu_state();
                let name = self.name.clone();
                r.map_err(|e| HarnessError::Call {
                    instance: name.clone(),
                    function: "fmi2GetFMUstate",
                    time_s: self.time_s,
                    status: format!("{e:?}"),
                    log: take_messages(&name),
                })?
            }
        };
        let bytes = self.instance.serialize_fmu_state(&state);
        self.state = Some(state);
        bytes.map_err(|e| HarnessError::Call {
            instance: self.name.clone(),
            function: "fmi2SerializeFMUstate",
            time_s: self.time_s,
            status: format!("{e:?}"),
            log: take_messages(&self.name),
        })
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<()> {
        let state = self
            .instance
            .deserialize_fmu_state(bytes)
            .map_err(|e| HarnessError::Call {
                instance: self.name.clone(),
                function: "fmi2DeSerializeFMUstate",
                time_s: self.time_s,
                status: format!("{e:?}"),
                log: take_messages(&self.name),
            })?;
        let status = self.instance.set_fmu_state(&state);
        self.check("fmi2SetFMUstate", status.ok())
    }
}
