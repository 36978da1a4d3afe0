//! The `plant_linear_motor` FMU: the linear motor machine behind the shared FMI 2.0 CS layer.

fmi2_export::export_fmi2!(plant_physics::LinearMotorPlant);
