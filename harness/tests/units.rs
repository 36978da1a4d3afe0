//! Every connection of the system, as the SSP export writes it for each machine of the
//! catalogue, joins two variables that declare the same unit: a master that checks units
//! (OMSimulator refuses a connection N.m -> N) accepts every machine.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Read;

use harness::scenario::{PlantKind, paper};
use model_description::{ModelDescription, VariableKind};

/// The unit `name` declares in `md` ("" for none).
fn unit(md: &ModelDescription, name: &str) -> String {
    match &md.variable(name).unwrap().1.kind {
        VariableKind::Real(r) => r.unit.clone().unwrap_or_default(),
        _ => String::new(),
    }
}

/// The (start element, start connector, end element, end connector) of each connection.
fn connections(ssd: &str) -> Vec<[String; 4]> {
    let attribute = |line: &str, key: &str| {
        let start = line.find(&format!("{key}=\"")).unwrap() + key.len() + 2;
        line[start..start + line[start..].find('"').unwrap()].to_string()
    };
    ssd.lines()
        .filter(|l| l.contains("<ssd:Connection "))
        .map(|l| {
            [
                attribute(l, "startElement"),
                attribute(l, "startConnector"),
                attribute(l, "endElement"),
                attribute(l, "endConnector"),
            ]
        })
        .collect()
}

fn description(fmu: &std::path::Path) -> ModelDescription {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    ModelDescription::parse(&xml).unwrap()
}

#[test]
fn every_connection_joins_variables_of_one_unit_on_every_machine() {
    let fmus = harness::package::packaged_fmus().expect("packaging the FMUs");
    let dir = tempfile::tempdir().unwrap();
    for plant in PlantKind::all() {
        let mut scenario = paper();
        scenario.plant = plant;
        let out = dir.path().join(format!("{}.ssp", plant.name()));
        let written = harness::ssp::export(&scenario, &fmus, &out).unwrap();
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&written).unwrap()).unwrap();
        let mut ssd = String::new();
        zip.by_name("SystemStructure.ssd")
            .unwrap()
            .read_to_string(&mut ssd)
            .unwrap();
        let md = |element: &str| match element {
            "controller" => description(&fmus.join(format!(
                "{}.fmu",
                harness::catalogue::CONTROLLER.model_identifier
            ))),
            _ => description(&fmus.join(format!("{}.fmu", plant.model_identifier()))),
        };
        let found = connections(&ssd);
        // y, mu, p_vessel, z and the machine type into the controller, u into the plant.
        assert_eq!(found.len(), 6, "{}: {found:?}", plant.name());
        for [from, from_name, to, to_name] in found {
            let base = |element: &str, name: &str| {
                md(element)
                    .variable(name)
                    .map(|(_, v)| v.kind.base_type())
                    .unwrap()
            };
            assert_eq!(
                base(&from, &from_name),
                base(&to, &to_name),
                "{}: {from}.{from_name} -> {to}.{to_name}: one type at both ends",
                plant.name()
            );
            let (a, b) = (unit(&md(&from), &from_name), unit(&md(&to), &to_name));
            assert_eq!(
                a,
                b,
                "{}: {from}.{from_name} [{a}] -> {to}.{to_name} [{b}]",
                plant.name()
            );
        }
    }
}
