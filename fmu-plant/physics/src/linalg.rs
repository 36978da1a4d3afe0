//! Small dense linear algebra on fixed-size arrays (no allocation): the matrix exponential and
//! the exact zero-order-hold discretization of x' = A x + B w that the plants step with.

// Index loops mirror the matrix notation of the formulas; iterator chains would hide it.
#![allow(clippy::needless_range_loop)]

/// An N x N matrix, row-major.
pub type Mat<const N: usize> = [[f64; N]; N];

pub fn identity<const N: usize>() -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

pub fn mul<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik == 0.0 {
                continue;
            }
            for j in 0..N {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

pub fn mul_vec<const N: usize>(a: &Mat<N>, x: &[f64; N]) -> [f64; N] {
    let mut y = [0.0; N];
    for i in 0..N {
        y[i] = a[i].iter().zip(x).map(|(aij, xj)| aij * xj).sum();
    }
    y
}

fn norm_inf<const N: usize>(a: &Mat<N>) -> f64 {
    a.iter()
        .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Solve A X = B by Gaussian elimination with partial pivoting; `None` if A is singular.
pub fn solve<const N: usize>(mut a: Mat<N>, mut b: Mat<N>) -> Option<Mat<N>> {
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col] == 0.0 || !a[pivot][col].is_finite() {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..N {
            let f = a[row][col] / a[col][col];
            if f == 0.0 {
                continue;
            }
            for k in col..N {
                a[row][k] -= f * a[col][k];
            }
            for k in 0..N {
                b[row][k] -= f * b[col][k];
            }
        }
    }
    for col in (0..N).rev() {
        for k in 0..N {
            let mut s = b[col][k];
            for j in col + 1..N {
                s -= a[col][j] * b[j][k];
            }
            b[col][k] = s / a[col][col];
        }
    }
    Some(b)
}

/// Diagonal scaling by powers of two that balances row and column norms (exact in floating
/// point): the plants mix newtons, metres and volts, and an unbalanced matrix loses accuracy
/// in the exponential.
fn balance<const N: usize>(a: &mut Mat<N>) -> [f64; N] {
    let mut d = [1.0; N];
    for _ in 0..64 {
        let mut converged = true;
        for i in 0..N {
            let c: f64 = (0..N).filter(|&j| j != i).map(|j| a[j][i].abs()).sum();
            let r: f64 = (0..N).filter(|&j| j != i).map(|j| a[i][j].abs()).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let mut cc = c;
            let mut rr = r;
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc > rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * (c + r) {
                converged = false;
                d[i] *= f;
                for j in 0..N {
                    a[i][j] /= f;
                    a[j][i] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// The matrix exponential e^A: balancing, scaling and squaring, and a (6,6) Pade approximant
/// (relative error about 3e-16 for the scaled norm <= 1/2, Moler and Van Loan).
pub fn expm<const N: usize>(a: &Mat<N>) -> Option<Mat<N>> {
    let mut a = *a;
    if a.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    let d = balance(&mut a);
    let norm = norm_inf(&a);
    let squarings = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(squarings);
    for row in a.iter_mut() {
        for x in row.iter_mut() {
            *x *= scale;
        }
    }
    // Pade coefficients c_k = (2q - k)! q! / ((2q)! k! (q - k)!), q = 6.
    const C: [f64; 7] = [
        1.0,
        0.5,
        5.0 / 44.0,
        1.0 / 66.0,
        1.0 / 792.0,
        1.0 / 15840.0,
        1.0 / 665280.0,
    ];
    let mut power = identity::<N>();
    let mut num = identity::<N>();
    let mut den = identity::<N>();
    for (k, c) in C.iter().enumerate().skip(1) {
        power = mul(&power, &a);
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        for i in 0..N {
            for j in 0..N {
                num[i][j] += c * power[i][j];
                den[i][j] += sign * c * power[i][j];
            }
        }
    }
    let mut e = solve(den, num)?;
    for _ in 0..squarings {
        e = mul(&e, &e);
    }
    // Undo the balancing: e^A = D e^(D^-1 A D) D^-1.
    for i in 0..N {
        for j in 0..N {
            e[i][j] *= d[i] / d[j];
        }
    }
    Some(e)
}

/// The exact discretization over a step `h` of x' = A x + B w with w held constant:
/// x(t+h) = Ad x(t) + Bd w. `N` states, `M` inputs, `T` = N + M (the augmented size).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Discrete<const N: usize, const M: usize> {
    #[serde(with = "serde_mat")]
    pub ad: [[f64; N]; N],
    #[serde(with = "serde_mat")]
    pub bd: [[f64; M]; N],
}

impl<const N: usize, const M: usize> Discrete<N, M> {
    /// Build from the exponential of the augmented matrix [[A h, B h], [0, 0]].
    pub fn zoh<const T: usize>(a: &[[f64; N]; N], b: &[[f64; M]; N], h: f64) -> Option<Self> {
        if T != N + M {
            return None;
        }
        let mut aug = [[0.0; T]; T];
        for i in 0..N {
            for j in 0..N {
                aug[i][j] = a[i][j] * h;
            }
            for j in 0..M {
                aug[i][N + j] = b[i][j] * h;
            }
        }
        let e = expm(&aug)?;
        let mut ad = [[0.0; N]; N];
        let mut bd = [[0.0; M]; N];
        for i in 0..N {
            ad[i].copy_from_slice(&e[i][..N]);
            bd[i].copy_from_slice(&e[i][N..]);
        }
        Some(Self { ad, bd })
    }

    pub fn step(&self, x: &[f64; N], w: &[f64; M]) -> [f64; N] {
        let mut y = [0.0; N];
        for i in 0..N {
            let mut s = 0.0;
            for j in 0..N {
                s += self.ad[i][j] * x[j];
            }
            for j in 0..M {
                s += self.bd[i][j] * w[j];
            }
            y[i] = s;
        }
        y
    }
}

/// A discretization kept for its key (the stiffness and step it was built for) and rebuilt
/// only when the key changes. `T` = N + M.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CachedZoh<const N: usize, const M: usize> {
    key: Option<(f64, f64)>,
    discrete: Option<Discrete<N, M>>,
}

impl<const N: usize, const M: usize> Default for CachedZoh<N, M> {
    fn default() -> Self {
        Self {
            key: None,
            discrete: None,
        }
    }
}

impl<const N: usize, const M: usize> CachedZoh<N, M> {
    /// Step x with the held inputs w over h, rebuilding the discretization with `system` when
    /// (stiffness, h) differs from the cached key. `None` if the exponential fails.
    pub fn step<const T: usize>(
        &mut self,
        stiffness: f64,
        h: f64,
        system: impl FnOnce() -> ([[f64; N]; N], [[f64; M]; N]),
        x: &[f64; N],
        w: &[f64; M],
    ) -> Option<[f64; N]> {
        if self.key != Some((stiffness, h)) || self.discrete.is_none() {
            let (a, b) = system();
            self.discrete = Some(Discrete::zoh::<T>(&a, &b, h)?);
            self.key = Some((stiffness, h));
        }
        self.discrete.as_ref().map(|d| d.step(x, w))
    }

    pub fn invalidate(&mut self) {
        self.key = None;
    }
}

/// serde for fixed-size 2-D arrays (serde implements arrays only up to 32 elements per level,
/// which is enough, but not for const-generic lengths).
mod serde_mat {
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::ser::SerializeSeq;
    use serde::{Deserializer, Serializer};

    pub fn serialize<S: Serializer, const R: usize, const C: usize>(
        m: &[[f64; C]; R],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(R * C))?;
        for row in m {
            for x in row {
                seq.serialize_element(x)?;
            }
        }
        seq.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const R: usize, const C: usize>(
        d: D,
    ) -> Result<[[f64; C]; R], D::Error> {
        struct V<const R: usize, const C: usize>;
        impl<'de, const R: usize, const C: usize> Visitor<'de> for V<R, C> {
            type Value = [[f64; C]; R];
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "{} numbers", R * C)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut m = [[0.0; C]; R];
                for (k, slot) in m.iter_mut().flatten().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(k, &self))?;
                }
                Ok(m)
            }
        }
        d.deserialize_seq(V::<R, C>)
    }
}

/// The most RK4 substeps one communication step may take.
pub const MAX_SUBSTEPS: usize = 1_000_000;

/// How many substeps of at most `max_substep_s` cover `step_s`; `None` beyond [`MAX_SUBSTEPS`]
/// (a step that long would stall the caller).
pub fn substeps(step_s: f64, max_substep_s: f64) -> Option<usize> {
    let n = (step_s / max_substep_s).ceil().max(1.0);
    (n.is_finite() && n <= MAX_SUBSTEPS as f64).then_some(n as usize)
}

/// One classical Runge-Kutta step of x' = f(x).
pub fn rk4<const N: usize>(x: &[f64; N], h: f64, f: impl Fn(&[f64; N]) -> [f64; N]) -> [f64; N] {
    let add = |a: &[f64; N], b: &[f64; N], s: f64| -> [f64; N] {
        let mut c = *a;
        for i in 0..N {
            c[i] += s * b[i];
        }
        c
    };
    let k1 = f(x);
    let k2 = f(&add(x, &k1, h / 2.0));
    let k3 = f(&add(x, &k2, h / 2.0));
    let k4 = f(&add(x, &k3, h));
    let mut y = *x;
    for i in 0..N {
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_of_a_rotation_is_exact() {
        let w = 3.0;
        let e = expm(&[[0.0, w], [-w, 0.0]]).unwrap();
        assert!((e[0][0] - w.cos()).abs() < 1e-14);
        assert!((e[0][1] - w.sin()).abs() < 1e-14);
        assert!((e[1][0] + w.sin()).abs() < 1e-14);
    }

    #[test]
    fn exponential_of_a_stiff_badly_scaled_oscillator() {
        // m x'' + c x' + k x = 0 with k = 4e8, m = 15: compare with the analytic solution.
        let (m, c, k) = (15.0, 2000.0, 4.0e8);
        let h = 1e-3;
        let a = [[0.0, h], [-k / m * h, -c / m * h]];
        let e = expm(&a).unwrap();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wn = (k / m).sqrt();
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let decay = (-zeta * wn * h).exp();
        let x_of_x0 = decay * ((wd * h).cos() + zeta * wn / wd * (wd * h).sin());
        let v_of_x0 = -decay * wn * wn / wd * (wd * h).sin();
        assert!(
            (e[0][0] - x_of_x0).abs() < 1e-12,
            "{} vs {}",
            e[0][0],
            x_of_x0
        );
        assert!((e[1][0] - v_of_x0).abs() / v_of_x0.abs() < 1e-12);
    }

    #[test]
    fn zoh_of_a_first_order_lag() {
        let tau = 0.01;
        let h = 1e-3;
        let d = Discrete::<1, 1>::zoh::<2>(&[[-1.0 / tau]], &[[1.0 / tau]], h).unwrap();
        let a = (-h / tau).exp();
        assert!((d.ad[0][0] - a).abs() < 1e-15);
        assert!((d.bd[0][0] - (1.0 - a)).abs() < 1e-15);
    }

    #[test]
    fn rk4_agrees_with_the_exponential() {
        let a = [[0.0, 1.0], [-400.0, -4.0]];
        let e = expm(&[[0.0, 0.01], [-4.0, -0.04]]).unwrap();
        let mut x = [1.0, 0.0];
        for _ in 0..100 {
            x = rk4(&x, 1e-4, |x| mul_vec(&a, x));
        }
        let exact = mul_vec(&e, &[1.0, 0.0]);
        assert!((x[0] - exact[0]).abs() < 1e-9);
        assert!((x[1] - exact[1]).abs() < 1e-7);
    }

    #[test]
    fn singular_and_non_finite_are_refused() {
        assert!(solve([[1.0, 2.0], [2.0, 4.0]], identity()).is_none());
        assert!(expm(&[[f64::NAN]]).is_none());
    }
}
