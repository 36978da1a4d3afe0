//! A plant FMU whose importer passes no fmuResourceLocation (NULL or empty, as some do) finds
//! the resources/ of its unpacked archive from its own library's path, says so in one log
//! line, and runs a table profile from the shipped table.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::ffi::CString;

use common::{OK, RawFmu};
use fmi_sys::fmi2 as b;

#[test]
fn a_plant_without_a_resource_location_finds_its_resources_beside_its_library() {
    let id = harness::catalogue::PLANTS[0].fmu.model_identifier;
    let f = RawFmu::open(id);
    let empty = CString::new("").unwrap();
    for (label, location) in [("null", std::ptr::null()), ("empty", empty.as_ptr())] {
        let name = CString::new(format!("no-location-{label}")).unwrap();
        let callbacks = f.callbacks();
        // SAFETY: the strings are NUL-terminated and outlive the call; the callbacks are the
        // FMU's own test log.
        let c = unsafe {
            f.lib.fmi2Instantiate(
                name.as_ptr(),
                b::fmi2Type_fmi2CoSimulation,
                f.guid.as_ptr(),
                location,
                &callbacks,
                0,
                1,
            )
        };
        assert!(!c.is_null(), "{label}");
        let (profile, table) = (f.vr("K_sp_profile"), f.vr("K_sp_table"));
        let file = CString::new("paper_fig2.csv").unwrap();
        let file_ptr = file.as_ptr();
        // SAFETY: one value reference and one value each, as the counts say.
        unsafe {
            assert_eq!(f.lib.fmi2SetInteger(c, &profile, 1, &2), OK);
            assert_eq!(f.lib.fmi2SetString(c, &table, 1, &file_ptr), OK);
        }
        f.initialize(c);
        let messages = f.messages(&format!("no-location-{label}"));
        assert!(
            messages
                .iter()
                .any(|m| m.contains("no fmuResourceLocation given") && m.contains("resources")),
            "{label}: {messages:?}"
        );
        // Initialization found and read the table (it refuses a table it cannot find): K_sp at
        // cycle 0 is the table's first row.
        let k = f.get_real(c, "K_sp");
        assert!((k / 3.5e7 - 1.0).abs() < 1e-9, "{label}: K_sp {k}");
        f.free(c);
    }
}
