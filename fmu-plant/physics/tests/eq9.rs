//! Each plant reduces to Eq. 9, tau y'' + y' = K K_sp u, in its linear regime, with K_sp the
//! specimen in series with the drive's own stiffness: the small-signal response u -> y from 0.1
//! to 10 Hz against K K_eff / (tau s^2 + s), at the largest and the smallest stiffness of the
//! paper. The deviations found are printed and bounded.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use model_api::{Model, ModelEnv, ModelVisitor};
use plant_physics::load_train::PROFILE_CONSTANT;

const K: f64 = 1.0 / 5000.0;
const TAU: f64 = 0.01;
const FREQUENCIES_HZ: [f64; 5] = [0.1, 0.3, 1.0, 3.0, 10.0];

/// A variable's accessors from the model's table, as a master finds them.
fn access<M: Model>(name: &str) -> &'static model_api::Access<M> {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .map(|v| &v.access)
        .unwrap_or_else(|| panic!("{} has no {name}", M::info().model_identifier))
}

/// The largest |G / G_eq9 - 1| over the frequencies, from sinusoidal runs of the command
/// `u` against the load cell's `y` (noise and offset off by default: y is the force).
fn worst_deviation<M: Model>(k_sp: f64, k_eff: f64) -> f64 {
    let model_api::Access::Real { set: Some(set), .. } = *access::<M>("u") else {
        panic!("u is not a settable real");
    };
    let model_api::Access::Real { get: force, .. } = *access::<M>("y") else {
        panic!("y is not a real");
    };
    let h = 1e-3;
    let amplitude_v = 0.05;
    let mut worst: f64 = 0.0;
    for f in FREQUENCIES_HZ {
        let mut m = M::new(&ModelEnv::default());
        let vars = M::variables();
        // Constant stiffness through the shared parameters.
        let set_param = |m: &mut M, name: &str, value: f64| {
            let v = vars.iter().find(|v| v.name == name).unwrap();
            match v.access {
                model_api::Access::Real { set: Some(s), .. } => s(m, value),
                model_api::Access::Integer { set: Some(s), .. } => s(m, value as i32),
                _ => panic!("{name} is not settable"),
            }
        };
        set_param(&mut m, "K_sp_profile", f64::from(PROFILE_CONSTANT));
        set_param(&mut m, "K_sp_const", k_sp);
        m.initialize(0.0).unwrap();
        let w = 2.0 * std::f64::consts::PI * f;
        // Settle for 2 periods (at least 0.5 s), then fit the fundamental over 2 periods.
        let settle = (2.0 / f).max(0.5);
        let total = settle + 2.0 / f;
        let n = (total / h).round() as u64;
        let (mut a, mut b, mut count) = (0.0, 0.0, 0.0);
        let y0 = force(&m);
        for k in 0..n {
            let t = k as f64 * h;
            // Hold the sample at the step's middle: the ZOH of the command.
            set(&mut m, amplitude_v * (w * (t + 0.5 * h)).sin());
            m.do_step(t, h).unwrap();
            let t1 = t + h;
            if t1 > settle {
                let y = force(&m) - y0;
                a += y * (w * t1).sin();
                b += y * (w * t1).cos();
                count += 1.0;
            }
        }
        let (re, im) = (2.0 * a / count, 2.0 * b / count);
        // y = re sin + im cos = |G| A sin(w t + phase): G = (re + j im) / A.
        let g = (re / amplitude_v, im / amplitude_v);
        // Eq. 9 on the stiffness the actuator sees: K K_eff / (j w (1 + j w tau)).
        let den = (-TAU * w * w, w);
        let mag2 = den.0 * den.0 + den.1 * den.1;
        let eq9 = (K * k_eff * den.0 / mag2, -K * k_eff * den.1 / mag2);
        let ratio = {
            let m2 = eq9.0 * eq9.0 + eq9.1 * eq9.1;
            (
                (g.0 * eq9.0 + g.1 * eq9.1) / m2,
                (g.1 * eq9.0 - g.0 * eq9.1) / m2,
            )
        };
        let dev = ((ratio.0 - 1.0).powi(2) + ratio.1.powi(2)).sqrt();
        println!(
            "{} K_sp {k_sp:.1e} at {f} Hz: |G/G_eq9 - 1| = {:.3} %",
            M::info().model_identifier,
            dev * 100.0
        );
        worst = worst.max(dev);
    }
    worst
}

/// A parameter's start value from the model's table, by name (what a modelDescription says).
fn parameter<M: Model>(name: &str) -> f64 {
    let m = M::new(&ModelEnv::default());
    match *access::<M>(name) {
        model_api::Access::Real { get, .. } => get(&m),
        _ => panic!("{name} is not a real"),
    }
}

/// Two springs in series, N/m.
fn series(a: f64, b: f64) -> f64 {
    a * b / (a + b)
}

/// The stiffness each drive puts in series with the specimen, from its parameters as a data
/// sheet gives them (docs/equations.md): the oil column 4 beta A^2 / V_t; the linear motor's
/// position loop K_f ki_speed; the geared motor's position loop N^2 k_i ki_speed / R (in series
/// with the gear mesh k_mesh where the backlash model is on).
fn drive_stiffness_n_per_m<M: Model>() -> f64 {
    match M::info().model_identifier {
        "plant_hydraulic" => {
            4.0 * parameter::<M>("beta") * parameter::<M>("A").powi(2) / parameter::<M>("V_t")
        }
        "plant_linear_motor" => parameter::<M>("K_f") * parameter::<M>("ki_speed"),
        "plant_dc_motor" => {
            let position_loop = parameter::<M>("N_gear").powi(2)
                * parameter::<M>("k_i")
                * parameter::<M>("ki_speed")
                / parameter::<M>("R");
            // The gear mesh is a spring only in the backlash model; without, the train is rigid.
            if parameter::<M>("backlash") > 0.0 {
                series(position_loop, parameter::<M>("k_mesh"))
            } else {
                position_loop
            }
        }
        id => panic!("{id} has no drive stiffness law: add its row here"),
    }
}

/// Every plant's response against Eq. 9 on K_sp in series with its drive: what is left is the
/// drive's own lag beyond tau (valve, current loop), well under this at 0.1-10 Hz.
const TOLERANCE: f64 = 0.01;

/// Runs the frequency response of every plant it visits against Eq. 9 on its series stiffness.
struct FollowsEq9(Vec<&'static str>);

impl ModelVisitor for FollowsEq9 {
    fn visit<M: Model>(&mut self) {
        let id = M::info().model_identifier;
        let drive = drive_stiffness_n_per_m::<M>();
        for k_sp in [3.5e7, 3.5e6] {
            let deviation = worst_deviation::<M>(k_sp, series(k_sp, drive));
            assert!(
                deviation < TOLERANCE,
                "{id} at K_sp {k_sp:.1e} (drive {drive:.3e} N/m in series): {deviation}"
            );
        }
        self.0.push(id);
    }
}

#[test]
fn every_plant_follows_eq_9() {
    let mut checked = FollowsEq9(Vec::new());
    plant_physics::visit_plants(&mut checked);
    assert_eq!(checked.0.len(), 3, "{:?}", checked.0);
}
