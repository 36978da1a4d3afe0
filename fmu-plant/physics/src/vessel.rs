//! The corrosion-fatigue autoclave (docs/machines.md, "The autoclave"): the specimen in a
//! pressure vessel, the pull rod through a dynamic seal to the actuator outside.
//!
//! ```text
//! p(t)    = min(p_set, p_rate t), after t_loss falling as exp(-(t - t_loss) / tau_loss)
//! end load  p A_net on the rod, outward (it pulls the specimen), A_net = A_rod - A_balance
//! seal      F_seal(v, p) = (F_seal0 + f_seal p) tanh(v / v_seal) + c_seal v, against the motion
//! rod       M z'' = F_drive - ... - F_seal(z', p) + p A_net - K_load z
//! cell      outside: y_cell = K_load z - p A_net + F_seal(z', p)   inside: y_cell = K_load z
//! ```
//!
//! The pressure is held over a communication step at its value at the step's middle: it
//! changes over minutes, a step is a millisecond.

use model_api::ModelError;
use serde::{Deserialize, Serialize};

use crate::smooth::tanh;

/// The vessel, its seal and where the load cell sits; `set_pressure_pa = 0` is no vessel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VesselParams {
    /// The test pressure the vessel is brought to, Pa (0 = no vessel).
    pub set_pressure_pa: f64,
    /// The pressurization rate from atmospheric at t = 0, Pa/s.
    pub pressure_rate_pa_per_s: f64,
    /// The rod's cross-section where it passes the seal, m².
    pub rod_area_m2: f64,
    /// The balance area of a pressure-balanced rod, m²: the end load acts on the
    /// difference (0 = a plain rod).
    pub balance_area_m2: f64,
    /// The seal's breakaway friction at atmospheric pressure, N.
    pub seal_friction_n: f64,
    /// The seal friction's growth with pressure, N/Pa.
    pub seal_friction_per_pa: f64,
    /// The speed over which the seal's friction is smoothed, m/s.
    pub seal_speed_m_per_s: f64,
    /// The seal's viscous friction, N·s/m.
    pub seal_viscous_n_s_per_m: f64,
    /// The load cell inside the vessel (it reads the specimen's force) instead of outside
    /// (the common case: it reads the rod's force, end load and seal friction included).
    pub cell_inside: bool,
    /// When the vessel starts to lose its pressure, s (negative: never).
    pub loss_time_s: f64,
    /// The time constant of that loss, s.
    pub loss_time_constant_s: f64,
}

impl Default for VesselParams {
    fn default() -> Self {
        Self {
            set_pressure_pa: 0.0,
            pressure_rate_pa_per_s: 1e6 / 60.0,
            rod_area_m2: std::f64::consts::PI * 0.01 * 0.01,
            balance_area_m2: 0.0,
            seal_friction_n: 50.0,
            seal_friction_per_pa: 1.3e-5,
            seal_speed_m_per_s: 2e-4,
            seal_viscous_n_s_per_m: 0.0,
            cell_inside: false,
            loss_time_s: -1.0,
            loss_time_constant_s: 10.0,
        }
    }
}

impl VesselParams {
    pub fn is_on(&self) -> bool {
        self.set_pressure_pa > 0.0
    }

    /// The checks a vessel's parameters must pass; an error names the parameter.
    pub fn validate(&self) -> Result<(), ModelError> {
        let invalid = |name: &str, reason: String| ModelError::InvalidParameter {
            name: name.into(),
            reason,
        };
        if !self.is_on() {
            return Ok(());
        }
        if self.balance_area_m2 > self.rod_area_m2 {
            return Err(invalid(
                "A_balance",
                format!(
                    "{} m2 is more than the rod's A_rod = {} m2: a balance area can at most cancel the rod's",
                    self.balance_area_m2, self.rod_area_m2
                ),
            ));
        }
        if !self.loss_time_s.is_finite() {
            return Err(invalid(
                "p_loss_time",
                "must be a number of seconds (negative: no loss)".into(),
            ));
        }
        Ok(())
    }

    /// The vessel pressure `time_s` after the run's start, Pa (atmospheric at the start).
    pub fn pressure_pa(&self, time_s: f64) -> f64 {
        if !self.is_on() {
            return 0.0;
        }
        let rising = |t: f64| (self.pressure_rate_pa_per_s * t.max(0.0)).min(self.set_pressure_pa);
        if self.loss_time_s >= 0.0 && time_s > self.loss_time_s {
            let decay = (-(time_s - self.loss_time_s) / self.loss_time_constant_s).exp();
            rising(self.loss_time_s) * decay
        } else {
            rising(time_s)
        }
    }

    /// The area the pressure pushes the rod out with, m².
    pub fn net_area_m2(&self) -> f64 {
        self.rod_area_m2 - self.balance_area_m2
    }

    /// The end load p A_net on the rod, outward, N.
    pub fn end_load_n(&self, pressure_pa: f64) -> f64 {
        pressure_pa * self.net_area_m2()
    }

    /// The seal's friction on the rod moving at `velocity_m_per_s`, against the motion, N.
    pub fn seal_friction_n(&self, velocity_m_per_s: f64, pressure_pa: f64) -> f64 {
        if !self.is_on() {
            return 0.0;
        }
        let coulomb = self.seal_friction_n + self.seal_friction_per_pa * pressure_pa;
        coulomb * tanh(velocity_m_per_s / self.seal_speed_m_per_s)
            + self.seal_viscous_n_s_per_m * velocity_m_per_s
    }

    /// The longest RK4 substep the seal's friction allows on a moving mass of `mass_kg` at
    /// the set pressure (see `SpecimenParams::friction_substep_limit_s`), s.
    pub fn seal_substep_limit_s(&self, mass_kg: f64) -> f64 {
        let coulomb = self.seal_friction_n + self.seal_friction_per_pa * self.set_pressure_pa;
        let damper = coulomb / self.seal_speed_m_per_s + self.seal_viscous_n_s_per_m;
        if self.is_on() && damper > 0.0 {
            2.0 * mass_kg / damper
        } else {
            f64::INFINITY
        }
    }

    /// What the load cell reads of the rod carrying `specimen_n`, N.
    pub fn cell_force_n(&self, specimen_n: f64, velocity_m_per_s: f64, pressure_pa: f64) -> f64 {
        if self.cell_inside || !self.is_on() {
            specimen_n
        } else {
            specimen_n - self.end_load_n(pressure_pa)
                + self.seal_friction_n(velocity_m_per_s, pressure_pa)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vessel() -> VesselParams {
        VesselParams {
            set_pressure_pa: 30e6,
            ..VesselParams::default()
        }
    }

    #[test]
    fn the_end_load_on_a_20_mm_rod_at_30_mpa_is_9_4_kn() {
        // p pi d^2 / 4 = 30e6 x pi x 0.02^2 / 4 = 9 424.8 N.
        let v = vessel();
        assert!((v.end_load_n(30e6) - 9_424.777_960_769_38).abs() < 1e-6);
        // A rod balanced to 90 % of its area carries a tenth.
        let balanced = VesselParams {
            balance_area_m2: 0.9 * v.rod_area_m2,
            ..v
        };
        assert!((balanced.end_load_n(30e6) / 942.477_796_076_938 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_seal_friction_grows_with_pressure_and_opposes_the_motion() {
        // (50 N + 1.3e-5 N/Pa x 30e6 Pa) = 440 N at a speed far above v_seal.
        let v = vessel();
        assert!((v.seal_friction_n(0.01, 30e6) - 440.0).abs() < 1e-6);
        assert!((v.seal_friction_n(-0.01, 30e6) + 440.0).abs() < 1e-6);
        assert!((v.seal_friction_n(0.01, 0.0) - 50.0).abs() < 1e-6);
        assert_eq!(v.seal_friction_n(0.0, 30e6), 0.0);
    }

    #[test]
    fn the_outside_cell_reads_the_rod_and_the_inside_cell_the_specimen() {
        let v = vessel();
        // Specimen 5 kN, rod moving out at 1 cm/s (tanh(100) = 1), 30 MPa: 5000 - 9424.8 + 440.
        let outside = v.cell_force_n(5000.0, 1e-2, 30e6);
        assert!((outside - (5000.0 - 9_424.777_960_769_38 + 440.0)).abs() < 1e-6);
        let inside = VesselParams {
            cell_inside: true,
            ..vessel()
        };
        assert_eq!(inside.cell_force_n(5000.0, 1e-3, 30e6), 5000.0);
    }

    #[test]
    fn the_pressure_rises_at_its_rate_holds_and_falls_after_a_loss() {
        let v = VesselParams {
            pressure_rate_pa_per_s: 0.1e6,
            loss_time_s: 500.0,
            loss_time_constant_s: 20.0,
            ..vessel()
        };
        assert_eq!(v.pressure_pa(0.0), 0.0);
        assert!((v.pressure_pa(100.0) - 10e6).abs() < 1e-6);
        assert_eq!(v.pressure_pa(400.0), 30e6);
        assert!((v.pressure_pa(520.0) / (30e6 * (-1.0f64).exp()) - 1.0).abs() < 1e-12);
        assert_eq!(VesselParams::default().pressure_pa(100.0), 0.0);
    }
}
