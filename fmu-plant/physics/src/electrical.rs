//! Three-phase current transforms of the linear motor's drive (amplitude-invariant form):
//! Clarke (a, b, c) -> (alpha, beta) and Park (alpha, beta) -> (d, q) at the electrical angle,
//! and their inverses.

/// Clarke transform, amplitude invariant: i_alpha = 2/3 (i_a - i_b/2 - i_c/2),
/// i_beta = (i_b - i_c) / sqrt(3).
pub fn clarke(a: f64, b: f64, c: f64) -> (f64, f64) {
    ((2.0 / 3.0) * (a - 0.5 * b - 0.5 * c), (b - c) / 3f64.sqrt())
}

/// Inverse Clarke transform (zero-sequence free).
pub fn inverse_clarke(alpha: f64, beta: f64) -> (f64, f64, f64) {
    let s = 3f64.sqrt() / 2.0;
    (alpha, -0.5 * alpha + s * beta, -0.5 * alpha - s * beta)
}

/// Park transform at electrical angle `theta` (rad): the rotating d-q frame.
pub fn park(alpha: f64, beta: f64, theta: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    (alpha * c + beta * s, -alpha * s + beta * c)
}

/// Inverse Park transform.
pub fn inverse_park(d: f64, q: f64, theta: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    (d * c - q * s, d * s + q * c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_recovers_d_and_q_at_any_angle() {
        for k in 0..100 {
            let theta = f64::from(k) * 0.37 - 10.0;
            let (d, q) = (1.5 * (f64::from(k) * 0.1).sin(), 40.0 - f64::from(k));
            let (alpha, beta) = inverse_park(d, q, theta);
            let (a, b, c) = inverse_clarke(alpha, beta);
            // Balanced phases.
            assert!((a + b + c).abs() < 1e-12);
            let (alpha2, beta2) = clarke(a, b, c);
            let (d2, q2) = park(alpha2, beta2, theta);
            assert!(
                (d2 - d).abs() < 1e-12 && (q2 - q).abs() < 1e-12,
                "{theta}: {d2} {q2}"
            );
        }
    }

    #[test]
    fn a_pure_q_current_gives_phase_currents_of_its_amplitude() {
        // i_q = 10 A at theta = 0: i_a = 0, i_b = 8.66, i_c = -8.66 (amplitude invariant).
        let (alpha, beta) = inverse_park(0.0, 10.0, 0.0);
        let (a, b, c) = inverse_clarke(alpha, beta);
        assert!(a.abs() < 1e-12);
        assert!((b - 10.0 * 3f64.sqrt() / 2.0).abs() < 1e-12);
        assert!((c + 10.0 * 3f64.sqrt() / 2.0).abs() < 1e-12);
        // The peak over a turn is the q amplitude.
        let peak = (0..3600)
            .map(|k| {
                let (al, be) = inverse_park(0.0, 10.0, f64::from(k) * 0.001745);
                inverse_clarke(al, be).0.abs()
            })
            .fold(0.0, f64::max);
        assert!((peak - 10.0).abs() < 1e-3);
    }
}
