//! The smooth sign of the friction laws (load train and vessel seal), evaluated at every
//! RK4 stage.

/// tanh(x) for the friction law, evaluated at every RK4 stage: from one exp where
/// |x| >= 1/2 (tanh |x| = 1 - 2 / (e^(2|x|) + 1), no cancellation there), libm's tanh
/// below, and +-1 beyond |x| = 19.1, where tanh rounds to 1. Within 2 units in the last
/// place of libm's at a fraction of its cost (docs/benchmarks.md).
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    if a < 0.5 || a.is_nan() {
        x.tanh()
    } else if a > 19.1 {
        1.0_f64.copysign(x)
    } else {
        (1.0 - 2.0 / ((2.0 * a).exp() + 1.0)).copysign(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_friction_laws_tanh_is_libms_to_a_few_ulp() {
        let mut worst_ulp: f64 = 0.0;
        let mut x = -40.0_f64;
        while x <= 40.0 {
            let (ours, libm) = (tanh(x), x.tanh());
            let ulp = (libm.abs().max(f64::MIN_POSITIVE) * f64::EPSILON).max(f64::MIN_POSITIVE);
            worst_ulp = worst_ulp.max((ours - libm).abs() / ulp);
            x += 1.0e-4 * std::f64::consts::E;
        }
        assert!(worst_ulp <= 2.5, "{worst_ulp} ulp");
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(19.2), 1.0);
        assert_eq!(tanh(-25.0), -1.0);
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(f64::INFINITY), 1.0);
    }
}
