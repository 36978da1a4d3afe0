//! The `plant_hydraulic` FMU: the servo-hydraulic machine behind the shared FMI 2.0 CS layer.

fmi2_export::export_fmi2!(plant_physics::HydraulicPlant);
