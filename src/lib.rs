//! Root package: holds the workspace integration tests (`tests/`) and benchmarks (`benches/`).
