//! The project's FMUs, from `catalogue.toml` at the workspace root (turned into Rust by the
//! build script): the one list that packaging, the CLI, the SSP export and the tests read.

/// One FMU of the project.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FmuEntry {
    pub model_identifier: &'static str,
    /// The cargo package of its cdylib crate.
    pub cargo_package: &'static str,
    /// A folder (relative to the workspace) packed into the FMU's resources/.
    pub resources: Option<&'static str>,
    /// A title for tables and figures.
    pub title: &'static str,
}

/// One machine: its plant FMU, its name in the CLI and scenario files, and the controller's
/// `actuator` code for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantEntry {
    pub name: &'static str,
    pub actuator: i32,
    /// (controller parameter, plant parameter) pairs that are one physical quantity.
    pub shared: &'static [(&'static str, &'static str)],
    pub fmu: FmuEntry,
}

include!(concat!(env!("OUT_DIR"), "/catalogue.rs"));

/// Every FMU: the controller, then the plants.
pub fn all() -> impl Iterator<Item = &'static FmuEntry> {
    std::iter::once(&CONTROLLER).chain(PLANTS.iter().map(|p| &p.fmu))
}

/// The plant called `name`.
pub fn plant(name: &str) -> Option<&'static PlantEntry> {
    PLANTS.iter().find(|p| p.name == name)
}

/// The plant names, for messages: "hydraulic, dc-motor or linear-motor".
pub fn plant_names() -> String {
    let names: Vec<&str> = PLANTS.iter().map(|p| p.name).collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => (*last).to_string(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_catalogue_names_each_fmu_once() {
        let ids: Vec<&str> = all().map(|f| f.model_identifier).collect();
        let mut unique = ids.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), ids.len(), "{ids:?}");
        assert!(plant("hydraulic").is_some());
        assert_eq!(plant_names(), "hydraulic, dc-motor or linear-motor");
    }
}
