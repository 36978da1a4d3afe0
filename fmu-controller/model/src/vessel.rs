//! The autoclave as the controller sees it (docs/machines.md, "The autoclave"): a load cell
//! outside the vessel reads the rod's force, the specimen's less the end load p A_end plus the
//! seal's friction; the actuator's force carries both too. The controller adds back what a
//! lab can: the measured vessel pressure times the rod's nameplate area, and the seal
//! friction from its data sheet, (F0 + f_p p) in the direction the force is asked to move.

use serde::{Deserialize, Serialize};

/// Where the smoothed direction of the seal friction saturates, as a fraction of the
/// reference's peak rate 2 pi f A_d: the friction estimate turns over within 5 % of it.
pub const DIRECTION_FRACTION: f64 = 0.05;

/// What the controller is told of the vessel: nameplate and data-sheet values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RodCompensation {
    /// The rod's end-load area A_rod - A_balance, m² (0 = no end load is added back).
    pub end_area_m2: f64,
    /// The seal's friction at atmospheric pressure, N (0 with f_p = 0: none added back).
    pub seal_friction_n: f64,
    /// Its growth with pressure, N/Pa.
    pub seal_friction_per_pa: f64,
    /// The load cell sits inside the vessel: y is the specimen's force already.
    pub cell_inside: bool,
}

impl RodCompensation {
    /// The smoothed direction the force is asked to move, -1 .. 1, from the reference's rate
    /// against its peak 2 pi f A_d: the rod moves with the specimen's force.
    pub fn direction(rate_n_per_s: f64, peak_rate_n_per_s: f64) -> f64 {
        let scale = DIRECTION_FRACTION * peak_rate_n_per_s;
        if scale > 0.0 {
            (rate_n_per_s / scale).tanh()
        } else {
            0.0
        }
    }

    /// The seal's friction at `p_pa` by its data sheet, N.
    pub fn data_sheet_friction_n(&self, p_pa: f64) -> f64 {
        self.seal_friction_n + self.seal_friction_per_pa * p_pa
    }

    /// The end load p A_end, N.
    pub fn end_load_n(&self, p_pa: f64) -> f64 {
        p_pa * self.end_area_m2
    }

    /// What the rod adds to the specimen's force between it and the actuator, N: the seal's
    /// `friction_n` in `direction` less the end load at `p_pa`.
    pub fn rod_force_n(&self, p_pa: f64, friction_n: f64, direction: f64) -> f64 {
        friction_n * direction - self.end_load_n(p_pa)
    }

    /// The specimen's force from the load cell's reading `y`, N.
    pub fn specimen_force_n(&self, y: f64, rod_force_n: f64) -> f64 {
        if self.cell_inside { y } else { y - rod_force_n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rod_force_is_the_end_load_and_the_seals_friction_against_the_motion() {
        // 20 mm rod at 30 MPa: 9 424.8 N out; seal 50 N + 1.3e-5 N/Pa x 30 MPa = 440 N.
        let c = RodCompensation {
            end_area_m2: std::f64::consts::PI * 1e-4,
            seal_friction_n: 50.0,
            seal_friction_per_pa: 1.3e-5,
            cell_inside: false,
        };
        let end = 30e6 * std::f64::consts::PI * 1e-4;
        let friction = c.data_sheet_friction_n(30e6);
        assert!((friction - 440.0).abs() < 1e-9);
        // Rising fast (tanh(20) = 1): the seal resists the rod moving out.
        let direction = RodCompensation::direction(1000.0, 1000.0);
        let rising = c.rod_force_n(30e6, friction, direction);
        assert!((rising - (440.0 - end)).abs() < 1e-6, "{rising}");
        let held = c.rod_force_n(30e6, friction, RodCompensation::direction(0.0, 1000.0));
        assert!((held + end).abs() < 1e-9);
        // Outside, the cell's y = F_spec + rod force: the specimen's is y less it.
        assert!((c.specimen_force_n(-4000.0, held) - (-4000.0 + end)).abs() < 1e-9);
        let inside = RodCompensation {
            cell_inside: true,
            ..c
        };
        assert_eq!(inside.specimen_force_n(5000.0, held), 5000.0);
    }
}
