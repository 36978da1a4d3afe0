//! Write `modelDescription/<modelIdentifier>.xml` for every model from its variable table —
//! the one declaration of each variable. `cargo run --bin write-model-descriptions`; the
//! test `tests/model_descriptions.rs` fails (in CI too) while a committed file differs.

use std::process::ExitCode;

use model_api::{Model, ModelVisitor};
use model_description::generate_xml;

/// Writes each model's file; the first failure is kept and stops the rest.
struct Writer(Result<(), String>);

impl ModelVisitor for Writer {
    fn visit<M: Model>(&mut self) {
        if self.0.is_err() {
            return;
        }
        let id = M::info().model_identifier;
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("modelDescription")
            .join(format!("{id}.xml"));
        self.0 = generate_xml::<M>()
            .map_err(|e| format!("{id}: {e}"))
            .and_then(|xml| {
                std::fs::write(&path, xml).map_err(|e| format!("{}: {e}", path.display()))
            });
        if self.0.is_ok() {
            println!("{}", path.display());
        }
    }
}

fn main() -> ExitCode {
    let mut writer = Writer(Ok(()));
    fatigue_fmi::visit_models(&mut writer);
    match writer.0 {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
