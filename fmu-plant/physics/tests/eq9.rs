//! Each plant reduces to Eq. 9, tau y'' + y' = K K_sp u, in its linear regime: the small-signal
//! response u -> y from 0.1 to 10 Hz against K K_sp / (tau s^2 + s), at the largest and the
//! smallest stiffness of the paper. The deviations found are printed and bounded.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use model_api::{Model, ModelEnv};
use plant_physics::load_train::PROFILE_CONSTANT;
use plant_physics::{DcMotorPlant, HydraulicPlant, LinearMotorPlant};

const K: f64 = 1.0 / 5000.0;
const TAU: f64 = 0.01;
const FREQUENCIES_HZ: [f64; 5] = [0.1, 0.3, 1.0, 3.0, 10.0];

/// The largest |G / G_eq9 - 1| over the frequencies, from sinusoidal runs.
fn worst_deviation<M: Model>(
    k_sp: f64,
    set: impl Fn(&mut M, f64),
    force: impl Fn(&M) -> f64,
) -> f64 {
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
        // Eq. 9: K K_sp / (j w (1 + j w tau)).
        let den = (-TAU * w * w, w);
        let mag2 = den.0 * den.0 + den.1 * den.1;
        let eq9 = (K * k_sp * den.0 / mag2, -K * k_sp * den.1 / mag2);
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

#[test]
fn hydraulic_plant_follows_eq_9() {
    // The finite oil column lowers the gain by K_sp / (K_sp + 4 beta A^2 / V_t): 8 % at 3.5e7.
    let hi = worst_deviation::<HydraulicPlant>(3.5e7, |m, u| m.u = u, |m| m.force_n());
    let lo = worst_deviation::<HydraulicPlant>(3.5e6, |m, u| m.u = u, |m| m.force_n());
    assert!(hi < 0.10, "{hi}");
    assert!(lo < 0.02, "{lo}");
}

#[test]
fn dc_motor_plant_follows_eq_9() {
    let hi = worst_deviation::<DcMotorPlant>(3.5e7, |m, u| m.u = u, |m| m.force_n());
    let lo = worst_deviation::<DcMotorPlant>(3.5e6, |m, u| m.u = u, |m| m.force_n());
    assert!(hi < 0.02, "{hi}");
    assert!(lo < 0.02, "{lo}");
}

#[test]
fn linear_motor_plant_follows_eq_9() {
    // The drive's position stiffness K_f ki_speed = 1.2e9 N/m in series with the specimen.
    let hi = worst_deviation::<LinearMotorPlant>(3.5e7, |m, u| m.u = u, |m| m.force_n());
    let lo = worst_deviation::<LinearMotorPlant>(3.5e6, |m, u| m.u = u, |m| m.force_n());
    assert!(hi < 0.04, "{hi}");
    assert!(lo < 0.02, "{lo}");
}
