//! The `fatigue_controller` FMU: the controller model behind the shared FMI 2.0 CS layer.

fmi2_export::export_fmi2!(controller_model::Controller);
