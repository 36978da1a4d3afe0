//! Builds the C shim of the FMI logger callback (see csrc/logger.c).
fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .compile("harness_fmi2_logger");
}
