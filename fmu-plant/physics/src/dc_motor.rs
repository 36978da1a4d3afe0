//! The electromechanical machine with a rotary DC motor: a velocity-PI drive with a reference
//! filter, the armature circuit, torque tau_m = k_i i_a, a gearbox and screw of ratio N
//! (theta = N z) and the specimen mechanics of Eq. 2-5, with an optional gearbox backlash.
//!
//! ```text
//! tau w_f' + w_f = K_w u,  K_w = K N          (drive's speed reference filter)
//! V = k_p (w_f - w) + k_i_v int (w_f - w)     (velocity PI)
//! L i' = V - R i - k_e w,  tau_m = k_t i
//! rigid:    J w' + B w + (K_sp / N^2) theta = tau_m - M g / N,  J = M/N^2 + J_m, B = B_sp/N^2 + B_m
//! backlash: J_m w' + B_m w = tau_m - F_c / N,  M z'' + B_sp z' + K_sp z = F_c - M g,
//!           F_c = k_g dz(theta/N - z) (+ c_g relative speed while engaged), dz = dead zone
//! ```
//!
//! The stiff velocity loop makes the integral term a position servo of stiffness
//! N^2 k_t k_i_v / R >> K_sp, so u -> y follows Eq. 9 with K = K_w / N and tau = the filter.
//! Without backlash the plant is linear and stepped exactly (matrix exponential); with
//! backlash with RK4 substeps.

use model_api::{DefaultExperiment, ModelError, ModelInfo, Variable};
use serde::{Deserialize, Serialize};

use crate::linalg::StiffnessZoh;
use crate::load_train::SpecimenParams;
use crate::plant::{Actuator, Plant};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DcMotorParams {
    pub velocity_gain_m_per_s_v: f64,
    pub reference_filter_s: f64,
    pub kp_v_s_per_rad: f64,
    pub ki_v_per_rad: f64,
    pub resistance_ohm: f64,
    pub inductance_h: f64,
    pub torque_constant_n_m_per_a: f64,
    pub back_emf_v_s_per_rad: f64,
    pub rotor_inertia_kg_m2: f64,
    pub rotor_damping_n_m_s_per_rad: f64,
    pub ratio_rad_per_m: f64,
    pub backlash_m: f64,
    pub mesh_stiffness_n_per_m: f64,
    pub mesh_damping_n_s_per_m: f64,
    pub max_substep_s: f64,
}

impl DcMotorParams {
    /// K_w = K N: motor speed reference per volt of command, rad/(s V).
    fn speed_gain(&self) -> f64 {
        self.velocity_gain_m_per_s_v * self.ratio_rad_per_m
    }
}

impl Default for DcMotorParams {
    fn default() -> Self {
        Self {
            velocity_gain_m_per_s_v: 1.0 / 5000.0,
            reference_filter_s: 0.01,
            kp_v_s_per_rad: 1.0,
            ki_v_per_rad: 4000.0,
            resistance_ohm: 1.0,
            inductance_h: 1e-4,
            torque_constant_n_m_per_a: 0.5,
            back_emf_v_s_per_rad: 0.5,
            rotor_inertia_kg_m2: 1e-4,
            rotor_damping_n_m_s_per_rad: 1e-3,
            ratio_rad_per_m: 2.0 * std::f64::consts::PI / 5e-3 * 10.0,
            backlash_m: 0.0,
            mesh_stiffness_n_per_m: 1e9,
            mesh_damping_n_s_per_m: 2e4,
            max_substep_s: 2e-5,
        }
    }
}

/// State indices: reference filter, PI integral, current, motor speed, motor angle, and the
/// load side (z, z') that moves with the motor when there is no backlash.
const WF: usize = 0;
const XI: usize = 1;
const I: usize = 2;
const W: usize = 3;
const TH: usize = 4;
const Z: usize = 5;
const ZD: usize = 6;

/// The dead band of a backlash of total width `2 half_width`: no transmission inside it.
pub fn dead_zone(relative_m: f64, half_width_m: f64) -> f64 {
    if relative_m > half_width_m {
        relative_m - half_width_m
    } else if relative_m < -half_width_m {
        relative_m + half_width_m
    } else {
        0.0
    }
}

/// The rotary DC-motor machine: [`DcMotorParams`] on the common [`Plant`] skeleton.
pub type DcMotorPlant = Plant<DcMotorParams, 7>;

static INFO: ModelInfo = ModelInfo {
    model_identifier: "plant_dc_motor",
    model_name: "Electromechanical fatigue testing machine, rotary DC motor",
    description: "Velocity-PI DC drive, armature circuit, gearbox and screw 1:N with optional backlash, specimen (Eq. 2-5); y = K_sp z, mu = tau_m = k_i i_a",
    version: env!("CARGO_PKG_VERSION"),
    default_experiment: DefaultExperiment {
        start_time_s: 0.0,
        stop_time_s: 200.0,
        step_size_s: 1e-3,
    },
};

type V = Variable<DcMotorPlant>;

static VARIABLES: &[V] = &crate::plant_variables!(V;
    V::input("u", "V", |m| m.u, |m, v| m.u = v).describe("Drive command (speed reference K_w u)"),
    V::output("y", "N", |m| m.load.measured_force(m.force_n())).describe("Specimen force measured by the load cell, y = K_sp z"),
    V::output("mu", "N.m", |m| m.load.measured_actuator(m.torque_n_m())).describe("Motor torque tau_m = k_i i_a from the measured armature current"),
    V::output("z", "m", |m| m.state()[Z]).describe("Actuator (load-side) displacement"),
    V::output("motor_speed", "rad/s", |m| m.state()[W]).describe("Motor speed"),
    V::output("armature_current", "A", |m| m.state()[I]).describe("Armature current i_a"),
    V::output("armature_voltage", "V", |m| m.voltage()).describe("Armature voltage commanded by the velocity PI"),
    V::parameter("K", "m/(s.V)", |m| m.actuator.velocity_gain_m_per_s_v, |m, v| m.actuator.velocity_gain_m_per_s_v = v)
        .positive()
        .describe("Velocity gain K = K_w / N of the drive (Eq. 9)"),
    V::parameter("tau_ref", "s", |m| m.actuator.reference_filter_s, |m, v| m.actuator.reference_filter_s = v)
        .positive()
        .describe("Time constant of the drive's speed reference filter; the tau of Eq. 9"),
    V::parameter("kp_speed", "V.s/rad", |m| m.actuator.kp_v_s_per_rad, |m, v| m.actuator.kp_v_s_per_rad = v)
        .min(0.0)
        .describe("Proportional gain of the velocity PI"),
    V::parameter("ki_speed", "V/rad", |m| m.actuator.ki_v_per_rad, |m, v| m.actuator.ki_v_per_rad = v)
        .positive()
        .describe("Integral gain of the velocity PI (sets the drive's position stiffness N^2 k_i ki_speed / R)"),
    V::parameter("R", "Ohm", |m| m.actuator.resistance_ohm, |m, v| m.actuator.resistance_ohm = v)
        .positive()
        .describe("Armature resistance"),
    V::parameter("L", "H", |m| m.actuator.inductance_h, |m, v| m.actuator.inductance_h = v)
        .positive()
        .describe("Armature inductance"),
    V::parameter("k_i", "N.m/A", |m| m.actuator.torque_constant_n_m_per_a, |m, v| m.actuator.torque_constant_n_m_per_a = v)
        .positive()
        .describe("Torque constant"),
    V::parameter("k_e", "V.s/rad", |m| m.actuator.back_emf_v_s_per_rad, |m, v| m.actuator.back_emf_v_s_per_rad = v)
        .min(0.0)
        .describe("Back-EMF constant"),
    V::parameter("J_m", "kg.m2", |m| m.actuator.rotor_inertia_kg_m2, |m, v| m.actuator.rotor_inertia_kg_m2 = v)
        .positive()
        .describe("Rotor inertia (with the gearbox's input side)"),
    V::parameter("B_m", "N.m.s/rad", |m| m.actuator.rotor_damping_n_m_s_per_rad, |m, v| m.actuator.rotor_damping_n_m_s_per_rad = v)
        .min(0.0)
        .describe("Viscous friction of the rotor"),
    V::parameter("N_gear", "1/m", |m| m.actuator.ratio_rad_per_m, |m, v| m.actuator.ratio_rad_per_m = v)
        .positive()
        .describe("Transmission ratio N = theta / z in rad/m (10:1 gearbox on a 5 mm lead screw)"),
    V::parameter("backlash", "m", |m| m.actuator.backlash_m, |m, v| m.actuator.backlash_m = v)
        .min(0.0)
        .describe("Total backlash of gearbox and screw, referred to the load side (0 = rigid)"),
    V::parameter("k_mesh", "N/m", |m| m.actuator.mesh_stiffness_n_per_m, |m, v| m.actuator.mesh_stiffness_n_per_m = v)
        .positive()
        .describe("With backlash: contact stiffness of the engaged transmission, load side"),
    V::parameter("c_mesh", "N.s/m", |m| m.actuator.mesh_damping_n_s_per_m, |m, v| m.actuator.mesh_damping_n_s_per_m = v)
        .min(0.0)
        .describe("With backlash: contact damping of the engaged transmission"),
    V::parameter("max_substep", "s", |m| m.actuator.max_substep_s, |m, v| m.actuator.max_substep_s = v)
        .range(1e-8, 1.0)
        .describe("Largest RK4 substep with backlash (the rigid plant is stepped exactly)"),
);

impl DcMotorPlant {
    pub fn torque_n_m(&self) -> f64 {
        self.actuator.torque_constant_n_m_per_a * self.state()[I]
    }

    fn voltage(&self) -> f64 {
        let x = self.state();
        self.actuator.kp_v_s_per_rad * (x[WF] - x[W]) + self.actuator.ki_v_per_rad * x[XI]
    }
}

impl DcMotorParams {
    /// The rigid plant, states [w_f, xi, i, w, theta], inputs [u, 1].
    fn rigid_system(&self, s: &SpecimenParams, k_sp: f64) -> ([[f64; 5]; 5], [[f64; 2]; 5]) {
        let m = self;
        let n = m.ratio_rad_per_m;
        let j = m.rotor_inertia_kg_m2 + s.moving_mass_kg / (n * n);
        let b = m.rotor_damping_n_m_s_per_rad + s.damping_n_s_per_m / (n * n);
        let (tau, l) = (m.reference_filter_s, m.inductance_h);
        let a = [
            [-1.0 / tau, 0.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, -1.0, 0.0],
            [
                m.kp_v_s_per_rad / l,
                m.ki_v_per_rad / l,
                -m.resistance_ohm / l,
                -(m.kp_v_s_per_rad + m.back_emf_v_s_per_rad) / l,
                0.0,
            ],
            [
                0.0,
                0.0,
                m.torque_constant_n_m_per_a / j,
                -b / j,
                -k_sp / (n * n) / j,
            ],
            [0.0, 0.0, 0.0, 1.0, 0.0],
        ];
        let bw = [
            [m.speed_gain() / tau, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, -s.moving_mass_kg * s.gravity_m_per_s2 / n / j],
            [0.0, 0.0],
        ];
        (a, bw)
    }
}

impl Actuator<7> for DcMotorParams {
    /// The exact step of the rigid plant's five states.
    type Zoh = StiffnessZoh<5, 2>;

    const DISPLACEMENT: usize = Z;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn variables() -> &'static [Variable<DcMotorPlant>] {
        VARIABLES
    }

    fn equilibrium(&self, specimen: &SpecimenParams, k_sp: f64) -> Result<[f64; 7], ModelError> {
        let m = self;
        let n = m.ratio_rad_per_m;
        // At rest holding the preload and the weight: the transmission carries F0 = y0 + M g.
        let load = specimen.preload_n + specimen.weight_n();
        let z0 = specimen.preload_n / k_sp;
        let engaged_offset = if m.backlash_m > 0.0 {
            load / m.mesh_stiffness_n_per_m + 0.5 * m.backlash_m * load.signum()
        } else {
            0.0
        };
        let current = load / (n * m.torque_constant_n_m_per_a);
        let integral = m.resistance_ohm * current / m.ki_v_per_rad;
        Ok([
            0.0,
            integral,
            current,
            0.0,
            n * (z0 + engaged_offset),
            z0,
            0.0,
        ])
    }

    fn nonlinear_substep(&self) -> Option<f64> {
        (self.backlash_m > 0.0).then_some(self.max_substep_s)
    }

    /// The plant with backlash: two masses coupled through the dead band.
    fn derivatives(&self, s: &SpecimenParams, x: &[f64; 7], u: f64, k_sp: f64) -> [f64; 7] {
        let m = self;
        let n = m.ratio_rad_per_m;
        let relative = x[TH] / n - x[Z];
        let half = 0.5 * m.backlash_m;
        let engaged = relative.abs() > half;
        let contact = m.mesh_stiffness_n_per_m * dead_zone(relative, half)
            + if engaged {
                m.mesh_damping_n_s_per_m * (x[W] / n - x[ZD])
            } else {
                0.0
            };
        let e = x[WF] - x[W];
        let voltage = m.kp_v_s_per_rad * e + m.ki_v_per_rad * x[XI];
        [
            (m.speed_gain() * u - x[WF]) / m.reference_filter_s,
            e,
            (voltage - m.resistance_ohm * x[I] - m.back_emf_v_s_per_rad * x[W]) / m.inductance_h,
            (m.torque_constant_n_m_per_a * x[I]
                - m.rotor_damping_n_m_s_per_rad * x[W]
                - contact / n)
                / m.rotor_inertia_kg_m2,
            x[W],
            x[ZD],
            (contact - s.damping_n_s_per_m * x[ZD] - k_sp * x[Z]) / s.moving_mass_kg
                - s.gravity_m_per_s2,
        ]
    }

    /// The rigid plant: the exact step of [w_f, xi, i, w, theta]; z and z' follow from theta
    /// and w through the transmission.
    fn linear_step(
        &self,
        specimen: &SpecimenParams,
        zoh: &mut Self::Zoh,
        k_sp: f64,
        h: f64,
        x: &[f64; 7],
        u: f64,
    ) -> Option<[f64; 7]> {
        let n = self.ratio_rad_per_m;
        let x5 = [x[WF], x[XI], x[I], x[W], x[TH]];
        let next = zoh.step::<7>(k_sp, h, |k| self.rigid_system(specimen, k), &x5, &[u, 1.0])?;
        Some([
            next[0],
            next[1],
            next[2],
            next[3],
            next[4],
            next[4] / n,
            next[3] / n,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load_train::PROFILE_CONSTANT;
    use model_api::{Model, ModelEnv};

    fn plant(backlash_m: f64) -> DcMotorPlant {
        let mut p = DcMotorPlant::new(&ModelEnv::default());
        p.specimen.profile = PROFILE_CONSTANT;
        p.actuator.backlash_m = backlash_m;
        p.initialize(0.0).unwrap();
        p
    }

    #[test]
    fn dead_zone_transmits_nothing_inside_the_band() {
        assert_eq!(dead_zone(0.4e-3, 0.5e-3), 0.0);
        assert_eq!(dead_zone(-0.5e-3, 0.5e-3), 0.0);
        assert!((dead_zone(0.7e-3, 0.5e-3) - 0.2e-3).abs() < 1e-15);
        assert!((dead_zone(-0.8e-3, 0.5e-3) + 0.3e-3).abs() < 1e-15);
        assert_eq!(dead_zone(1.0, 0.0), 1.0);
    }

    #[test]
    fn starts_at_rest_in_equilibrium_with_and_without_backlash() {
        for b in [0.0, 1e-4] {
            let mut p = plant(b);
            for n in 0..1000 {
                p.do_step(f64::from(n) * 1e-3, 1e-3).unwrap();
            }
            assert!(
                (p.force_n() - 5000.0).abs() < 1e-3,
                "backlash {b}: {}",
                p.force_n()
            );
            // Holding torque: (y0 + M g) / N.
            assert!((p.torque_n_m() - 5147.15 / p.actuator.ratio_rad_per_m).abs() < 1e-9);
        }
    }

    #[test]
    fn backlash_delays_the_response_to_a_reversal() {
        // From rest without preload, drive into compression: with backlash the motor first
        // crosses the dead band (0.2 mm) and the specimen only feels the weight of the moving
        // mass; without it the force follows at once.
        let drop = |b: f64| {
            let mut p = plant(b);
            p.specimen.preload_n = 0.0;
            p.initialize(0.0).unwrap();
            p.u = -20.0;
            for n in 0..20 {
                p.do_step(f64::from(n) * 1e-3, 1e-3).unwrap();
            }
            -p.force_n()
        };
        let rigid = drop(0.0);
        let lash = drop(2e-4);
        assert!(rigid > 1000.0, "{rigid}");
        // Only the weight M g = 147 N rests on the specimen while the band is crossed.
        assert!(lash < 200.0, "rigid {rigid}, with backlash {lash}");
    }
}
