//! What every plant shares: the moving mass on the specimen spring (Eq. 2, 6, 7), the preload,
//! and the K_sp(t) selection, with their FMU parameters declared once (`specimen_variables!`).

use model_api::ModelError;
use serde::{Deserialize, Serialize};

use crate::specimen::{ComplianceRamp, CtSpecimen, StiffnessProfile, check_a_over_w};

/// Selector values of the `K_sp_profile` parameter.
pub const PROFILE_CONSTANT: i32 = 0;
pub const PROFILE_COMPLIANCE_RAMP: i32 = 1;

/// Specimen and load-train parameters common to all plants (SI units, names as in the FMU).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenParams {
    pub moving_mass_kg: f64,
    pub damping_n_s_per_m: f64,
    pub gravity_m_per_s2: f64,
    pub preload_n: f64,
    pub profile: i32,
    pub stiffness_constant_n_per_m: f64,
    pub stiffness_start_n_per_m: f64,
    pub stiffness_end_n_per_m: f64,
    pub a_over_w_start: f64,
    pub a_over_w_end: f64,
    pub profile_cycles: f64,
    pub cycle_frequency_hz: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub thickness_m: f64,
    pub width_m: f64,
}

impl Default for SpecimenParams {
    fn default() -> Self {
        Self {
            moving_mass_kg: 15.0,
            damping_n_s_per_m: 2.0e3,
            gravity_m_per_s2: 9.81,
            preload_n: 5.0e3,
            profile: PROFILE_COMPLIANCE_RAMP,
            stiffness_constant_n_per_m: 3.5e7,
            stiffness_start_n_per_m: 3.5e7,
            stiffness_end_n_per_m: 3.5e6,
            a_over_w_start: 0.62,
            a_over_w_end: 0.87,
            profile_cycles: 200.0,
            cycle_frequency_hz: 1.0,
            youngs_modulus_pa: 205e9,
            poisson_ratio: 0.0,
            thickness_m: 12.5e-3,
            width_m: 50e-3,
        }
    }
}

impl SpecimenParams {
    /// The K_sp(t) the parameters select, checked; errors name the parameter.
    pub fn stiffness_profile(&self) -> Result<StiffnessProfile, ModelError> {
        match self.profile {
            PROFILE_CONSTANT => Ok(StiffnessProfile::Constant {
                stiffness_n_per_m: self.stiffness_constant_n_per_m,
            }),
            PROFILE_COMPLIANCE_RAMP => {
                let specimen = CtSpecimen {
                    youngs_modulus_pa: self.youngs_modulus_pa,
                    poisson_ratio: self.poisson_ratio,
                    thickness_m: self.thickness_m,
                    width_m: self.width_m,
                };
                specimen.validate(["E", "nu", "B_specimen", "W_specimen"])?;
                check_a_over_w("aW_start", self.a_over_w_start)?;
                check_a_over_w("aW_end", self.a_over_w_end)?;
                if self.a_over_w_end <= self.a_over_w_start {
                    return Err(ModelError::InvalidParameter {
                        name: "aW_end".into(),
                        reason: format!(
                            "{} must be greater than aW_start = {}: the crack only grows",
                            self.a_over_w_end, self.a_over_w_start
                        ),
                    });
                }
                if self.stiffness_end_n_per_m > self.stiffness_start_n_per_m {
                    return Err(ModelError::InvalidParameter {
                        name: "K_sp_end".into(),
                        reason: format!(
                            "{} must not exceed K_sp_start = {}: a growing crack lowers the stiffness",
                            self.stiffness_end_n_per_m, self.stiffness_start_n_per_m
                        ),
                    });
                }
                Ok(StiffnessProfile::Ramp(ComplianceRamp {
                    specimen,
                    a_over_w_start: self.a_over_w_start,
                    a_over_w_end: self.a_over_w_end,
                    cycles: self.profile_cycles,
                    stiffness_start_n_per_m: self.stiffness_start_n_per_m,
                    stiffness_end_n_per_m: self.stiffness_end_n_per_m,
                }))
            }
            other => Err(ModelError::InvalidParameter {
                name: "K_sp_profile".into(),
                reason: format!(
                    "{other} is not a profile (0 = constant, 1 = C(T) compliance ramp)"
                ),
            }),
        }
    }

    /// The gravity load of the moving parts, M_sp g, in N.
    pub fn weight_n(&self) -> f64 {
        self.moving_mass_kg * self.gravity_m_per_s2
    }
}

/// A plant's variable table: its own rows followed by the rows of [`SpecimenParams`] (for a
/// plant type whose field `specimen` holds them), as an array expression.
#[macro_export]
macro_rules! plant_variables {
    ($V:ty; $($row:expr),* $(,)?) => {
        [
        $($row,)*
        <$V>::parameter("M_sp", "kg", 15.0, |m| m.specimen.moving_mass_kg, |m, v| m.specimen.moving_mass_kg = v)
            .positive()
            .describe("Moving mass of the load train (piston or carriage, grips, specimen half)"),
        <$V>::parameter("B_sp", "N.s/m", 2.0e3, |m| m.specimen.damping_n_s_per_m, |m, v| m.specimen.damping_n_s_per_m = v)
            .min(0.0)
            .describe("Viscous damping of the moving parts"),
        <$V>::parameter("g", "m/s2", 9.81, |m| m.specimen.gravity_m_per_s2, |m, v| m.specimen.gravity_m_per_s2 = v)
            .min(0.0)
            .describe("Gravitational acceleration acting on the moving mass"),
        <$V>::parameter("y_start", "N", 5.0e3, |m| m.specimen.preload_n, |m, v| m.specimen.preload_n = v)
            .describe("Specimen force at the start (preload, the plant starts at rest in equilibrium)"),
        <$V>::integer_parameter("K_sp_profile", 1, |m| m.specimen.profile, |m, v| m.specimen.profile = v)
            .range(0.0, 1.0)
            .describe("Specimen stiffness over the run: 0 = constant K_sp_const, 1 = a/W ramp on the C(T) compliance curve"),
        <$V>::parameter("K_sp_const", "N/m", 3.5e7, |m| m.specimen.stiffness_constant_n_per_m, |m, v| m.specimen.stiffness_constant_n_per_m = v)
            .positive()
            .describe("Specimen stiffness of profile 0"),
        <$V>::parameter("K_sp_start", "N/m", 3.5e7, |m| m.specimen.stiffness_start_n_per_m, |m, v| m.specimen.stiffness_start_n_per_m = v)
            .positive()
            .describe("Profile 1: stiffness at aW_start (the compliance curve is mapped affinely onto it)"),
        <$V>::parameter("K_sp_end", "N/m", 3.5e6, |m| m.specimen.stiffness_end_n_per_m, |m, v| m.specimen.stiffness_end_n_per_m = v)
            .positive()
            .describe("Profile 1: stiffness at aW_end"),
        <$V>::parameter("aW_start", "1", 0.62, |m| m.specimen.a_over_w_start, |m, v| m.specimen.a_over_w_start = v)
            .range(0.2, 0.975)
            .describe("Profile 1: crack length over specimen width at the start"),
        <$V>::parameter("aW_end", "1", 0.87, |m| m.specimen.a_over_w_end, |m, v| m.specimen.a_over_w_end = v)
            .range(0.2, 0.975)
            .describe("Profile 1: crack length over specimen width at the end of the ramp"),
        <$V>::parameter("profile_cycles", "1", 200.0, |m| m.specimen.profile_cycles, |m, v| m.specimen.profile_cycles = v)
            .positive()
            .describe("Profile 1: load cycles over which a/W rises linearly from aW_start to aW_end"),
        <$V>::parameter("f_cycle", "Hz", 1.0, |m| m.specimen.cycle_frequency_hz, |m, v| m.specimen.cycle_frequency_hz = v)
            .positive()
            .describe("Loading frequency used to count cycles (cycles = f_cycle * t)"),
        <$V>::parameter("E", "Pa", 205e9, |m| m.specimen.youngs_modulus_pa, |m, v| m.specimen.youngs_modulus_pa = v)
            .positive()
            .describe("Young's modulus of the specimen material"),
        <$V>::parameter("nu", "1", 0.0, |m| m.specimen.poisson_ratio, |m, v| m.specimen.poisson_ratio = v)
            .range(0.0, 0.499)
            .describe("Poisson's ratio for E' = E/(1-nu^2); 0 = plane stress, E' = E"),
        <$V>::parameter("B_specimen", "m", 12.5e-3, |m| m.specimen.thickness_m, |m, v| m.specimen.thickness_m = v)
            .positive()
            .describe("C(T) specimen thickness B"),
        <$V>::parameter("W_specimen", "m", 50e-3, |m| m.specimen.width_m, |m, v| m.specimen.width_m = v)
            .positive()
            .describe("C(T) specimen width W"),
        ]
    };
}
