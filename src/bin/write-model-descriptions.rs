//! Write `modelDescription/<modelIdentifier>.xml` for every model from its variable table —
//! the one declaration of each variable. `cargo run --bin write-model-descriptions`; the
//! test `tests/model_descriptions.rs` fails (in CI too) while a committed file differs.

use std::process::ExitCode;

use controller_model::Controller;
use model_api::Model;
use model_description::generate_xml;
use plant_physics::{DcMotorPlant, HydraulicPlant, LinearMotorPlant};

fn write<M: Model>() -> Result<(), String> {
    let id = M::info().model_identifier;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("modelDescription")
        .join(format!("{id}.xml"));
    let xml = generate_xml::<M>().map_err(|e| format!("{id}: {e}"))?;
    std::fs::write(&path, xml).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("{}", path.display());
    Ok(())
}

fn main() -> ExitCode {
    let written = write::<Controller>()
        .and_then(|()| write::<HydraulicPlant>())
        .and_then(|()| write::<DcMotorPlant>())
        .and_then(|()| write::<LinearMotorPlant>());
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
