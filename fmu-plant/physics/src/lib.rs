//! Physics of the fatigue testing machines: actuators with their inner loops, the specimen
//! mechanics of the paper's Eq. 1-7, the C(T) specimen and K_sp(t), and the integrators.
//! Pure Rust: the FMUs export these models through `fmi2-export`.

pub mod dc_motor;
pub mod electrical;
pub mod hydraulic;
pub mod linalg;
pub mod linear_motor;
pub mod load_train;
pub mod plant;
pub mod sensors;
pub mod smooth;
pub mod specimen;
pub mod vessel;

pub use dc_motor::DcMotorPlant;
pub use hydraulic::HydraulicPlant;
pub use linear_motor::LinearMotorPlant;
pub use plant::{Actuator, Plant};

/// Every plant model, in catalogue order: the one list the XML writer, the tests and the
/// benches follow (`tests/model_descriptions.rs` checks it against catalogue.toml).
pub fn visit_plants(visitor: &mut impl model_api::ModelVisitor) {
    visitor.visit::<HydraulicPlant>();
    visitor.visit::<DcMotorPlant>();
    visitor.visit::<LinearMotorPlant>();
}
