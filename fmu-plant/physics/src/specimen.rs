//! The specimen: compact-tension C(T) compliance and stress intensity (ASTM E1820 / E647), and
//! the stiffness K_sp(t) a plant applies, selectable per run.

use model_api::ModelError;
use serde::{Deserialize, Serialize};

/// Geometry and elasticity of a compact-tension specimen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CtSpecimen {
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio for E' = E / (1 - nu^2); 0 gives E' = E (plane stress).
    pub poisson_ratio: f64,
    pub thickness_m: f64,
    pub width_m: f64,
}

/// The range of a/W in which the compliance polynomial is valid (ASTM E1820 A2).
pub const COMPLIANCE_AW_RANGE: (f64, f64) = (0.2, 0.975);

impl CtSpecimen {
    /// E' B v / P as a function of w = a/W (load-line compliance, normalized).
    pub fn normalized_compliance(w: f64) -> f64 {
        let lead = ((1.0 + w) / (1.0 - w)).powi(2);
        let poly = 2.1630 + 12.219 * w - 20.065 * w.powi(2) - 0.9925 * w.powi(3)
            + 20.609 * w.powi(4)
            - 9.9314 * w.powi(5);
        lead * poly
    }

    pub fn effective_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (1.0 - self.poisson_ratio * self.poisson_ratio)
    }

    /// Load-line compliance C = v / P in m/N.
    pub fn compliance_m_per_n(&self, a_over_w: f64) -> f64 {
        Self::normalized_compliance(a_over_w) / (self.effective_modulus_pa() * self.thickness_m)
    }

    /// Load-line stiffness 1 / C in N/m.
    pub fn stiffness_n_per_m(&self, a_over_w: f64) -> f64 {
        1.0 / self.compliance_m_per_n(a_over_w)
    }

    /// Stress-intensity range in MPa sqrt(m) for a force range `force_range_n` (ASTM E647).
    pub fn stress_intensity_range_mpa_sqrt_m(&self, force_range_n: f64, a_over_w: f64) -> f64 {
        let w = a_over_w;
        let shape = (2.0 + w) / (1.0 - w).powf(1.5)
            * (0.886 + 4.64 * w - 13.32 * w.powi(2) + 14.72 * w.powi(3) - 5.6 * w.powi(4));
        force_range_n / (self.thickness_m * self.width_m.sqrt()) * shape / 1e6
    }

    /// Check the geometry; errors name the parameter.
    pub fn validate(&self, names: [&str; 4]) -> Result<(), ModelError> {
        let values = [
            self.youngs_modulus_pa,
            self.poisson_ratio,
            self.thickness_m,
            self.width_m,
        ];
        for (i, (name, value)) in names.iter().zip(values).enumerate() {
            let ok = if i == 1 {
                (0.0..0.5).contains(&value)
            } else {
                value > 0.0 && value.is_finite()
            };
            if !ok {
                return Err(ModelError::InvalidParameter {
                    name: name.to_string(),
                    reason: if i == 1 {
                        format!("{value} must be in [0, 0.5)")
                    } else {
                        format!("{value} must be positive")
                    },
                });
            }
        }
        Ok(())
    }
}

/// Check that a crack ratio lies where the C(T) formulas hold.
pub fn check_a_over_w(name: &str, a_over_w: f64) -> Result<(), ModelError> {
    let (lo, hi) = COMPLIANCE_AW_RANGE;
    if a_over_w.is_finite() && (lo..=hi).contains(&a_over_w) {
        Ok(())
    } else {
        Err(ModelError::InvalidParameter {
            name: name.to_string(),
            reason: format!(
                "a/W = {a_over_w} is outside the C(T) compliance formula's range [{lo}, {hi}]"
            ),
        })
    }
}

/// K_sp along a crack ratio ramp: a/W rises linearly in cycles from `start` to `end`, the C(T)
/// compliance curve gives the shape, and an affine map in compliance makes both end stiffness
/// values exact (SYSTEM.md section 8: the paper's accelerated Fig. 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ComplianceRamp {
    pub specimen: CtSpecimen,
    pub a_over_w_start: f64,
    pub a_over_w_end: f64,
    pub cycles: f64,
    pub stiffness_start_n_per_m: f64,
    pub stiffness_end_n_per_m: f64,
}

impl ComplianceRamp {
    /// a/W after `cycles` load cycles.
    pub fn a_over_w(&self, cycles: f64) -> f64 {
        let s = (cycles / self.cycles).clamp(0.0, 1.0);
        self.a_over_w_start + (self.a_over_w_end - self.a_over_w_start) * s
    }

    pub fn stiffness_n_per_m(&self, cycles: f64) -> f64 {
        let c = |w| CtSpecimen::normalized_compliance(w);
        let (c0, c1) = (c(self.a_over_w_start), c(self.a_over_w_end));
        let (lo, hi) = (
            1.0 / self.stiffness_start_n_per_m,
            1.0 / self.stiffness_end_n_per_m,
        );
        let s = (c(self.a_over_w(cycles)) - c0) / (c1 - c0);
        1.0 / (lo + s * (hi - lo))
    }
}

/// How K_sp evolves during a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum StiffnessProfile {
    Constant { stiffness_n_per_m: f64 },
    Ramp(ComplianceRamp),
}

impl StiffnessProfile {
    pub fn stiffness_n_per_m(&self, cycles: f64) -> f64 {
        match self {
            StiffnessProfile::Constant { stiffness_n_per_m } => *stiffness_n_per_m,
            StiffnessProfile::Ramp(r) => r.stiffness_n_per_m(cycles),
        }
    }

    /// The crack length in m, where the profile knows one.
    pub fn crack_length_m(&self, cycles: f64) -> f64 {
        match self {
            StiffnessProfile::Constant { .. } => 0.0,
            StiffnessProfile::Ramp(r) => r.a_over_w(cycles) * r.specimen.width_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_specimen() -> CtSpecimen {
        CtSpecimen {
            youngs_modulus_pa: 205e9,
            poisson_ratio: 0.0,
            thickness_m: 12.5e-3,
            width_m: 50e-3,
        }
    }

    #[test]
    fn compliance_gives_the_reference_stiffness_values() {
        let s = paper_specimen();
        // About 6.9e7 N/m at a/W = 0.5 and 8.4e6 N/m at a/W = 0.8 (E = 205 GPa, B = 12.5 mm).
        let k05 = s.stiffness_n_per_m(0.5);
        let k08 = s.stiffness_n_per_m(0.8);
        assert!((k05 / 6.9e7 - 1.0).abs() < 0.01, "{k05}");
        assert!((k08 / 8.4e6 - 1.0).abs() < 0.01, "{k08}");
        // The paper's range 3.5e7 -> 3.5e6 N/m is a/W about 0.62 -> 0.87.
        assert!((s.stiffness_n_per_m(0.62) / 3.5e7 - 1.0).abs() < 0.05);
        assert!((s.stiffness_n_per_m(0.87) / 3.5e6 - 1.0).abs() < 0.1);
    }

    #[test]
    fn normalized_compliance_polynomial_at_a_hand_computed_point() {
        // w = 0.5: 9 * (2.163 + 6.1095 - 5.01625 - 0.1240625 + 1.2880625 - 0.31035625)
        let expected = 9.0 * (2.163 + 6.1095 - 5.01625 - 0.1240625 + 1.2880625 - 0.31035625);
        assert!((CtSpecimen::normalized_compliance(0.5) - expected).abs() < 1e-12);
    }

    #[test]
    fn stress_intensity_range_matches_the_e647_expression() {
        let s = paper_specimen();
        // w = 0.5: (2.5 / 0.5^1.5) * (0.886 + 2.32 - 3.33 + 1.84 - 0.35) = 7.0711 * 1.366
        let shape = 2.5 / 0.5f64.powf(1.5) * (0.886 + 2.32 - 3.33 + 1.84 - 0.35);
        let dk = s.stress_intensity_range_mpa_sqrt_m(6000.0, 0.5);
        let expected = 6000.0 / (12.5e-3 * 50e-3f64.sqrt()) * shape / 1e6;
        assert!((dk - expected).abs() < 1e-12);
        // By hand: 6000 N / (12.5 mm * sqrt(50 mm)) = 2.1466e6 Pa sqrt(m), times 9.659.
        assert!((dk - 20.73).abs() < 0.01, "{dk}");
    }

    #[test]
    fn ramp_hits_both_end_values_exactly_and_falls_monotonically() {
        let r = ComplianceRamp {
            specimen: paper_specimen(),
            a_over_w_start: 0.62,
            a_over_w_end: 0.87,
            cycles: 200.0,
            stiffness_start_n_per_m: 3.5e7,
            stiffness_end_n_per_m: 3.5e6,
        };
        assert!((r.stiffness_n_per_m(0.0) / 3.5e7 - 1.0).abs() < 1e-12);
        assert!((r.stiffness_n_per_m(200.0) / 3.5e6 - 1.0).abs() < 1e-12);
        assert!((r.stiffness_n_per_m(500.0) / 3.5e6 - 1.0).abs() < 1e-12);
        let mut last = f64::INFINITY;
        for n in 0..=200 {
            let k = r.stiffness_n_per_m(f64::from(n));
            assert!(k < last);
            last = k;
        }
    }

    #[test]
    fn bad_geometry_and_crack_ratio_are_refused_by_name() {
        let mut s = paper_specimen();
        s.width_m = 0.0;
        let e = s.validate(["E", "nu", "B", "W"]).unwrap_err();
        assert!(e.to_string().contains("parameter W"));
        assert!(check_a_over_w("aW_start", 0.99).is_err());
        assert!(check_a_over_w("aW_start", 0.5).is_ok());
    }
}
