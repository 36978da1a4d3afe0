//! The `plant_dc_motor` FMU: the rotary DC motor machine behind the shared FMI 2.0 CS layer.

fmi2_export::export_fmi2!(plant_physics::DcMotorPlant);
