//! Leg force laws: the radial force of a leg as a function of its compression, apart from how
//! a stance is solved. The integrated stance ([`super::IntegratedStance`]) integrates any law;
//! the closed-form models are derived for the linear spring ([`LinearSpring`]).
//!
//! Everything is dimensionless: lengths in leg lengths `l0`, forces in body weights `m g`, the
//! stiffness `K = k l0 / (m g)`. A law is given the stiffness `K` of the leg (the linear
//! spring's slope; another law's meaning of `K` is its own, documented with it) and the
//! compression `c = 1 - L`.

use std::fmt::Debug;

/// A leg's force law `F(c)`: positive pushes the body away from the foot. Its `Default` is
/// the law with its default parameters.
pub trait LegForce: Copy + Debug + Default + PartialEq + Send + Sync {
    /// The name of the integrated stance of a leg with this law among the dynamics (default
    /// `numerical`: the full equations, whatever the law).
    const DYNAMICS: &'static str = "numerical";

    /// Short name of the law, as scenarios and outputs name it.
    fn name(&self) -> &'static str;

    /// The law with its parameters from `settings` (default: the law's default).
    fn from_settings(settings: &super::StanceSettings) -> Self {
        let _ = settings;
        Self::default()
    }

    /// Leg force `F` at stiffness `k` and compression `c = 1 - L` (zero for `c <= 0`: the leg
    /// only pushes).
    fn force(&self, k: f64, c: f64) -> f64;

    /// `dF/dc`, the leg's local stiffness, at compression `c`.
    fn stiffness(&self, k: f64, c: f64) -> f64;

    /// Elastic energy stored at compression `c`: `U(c) = integral of F from 0 to c`, so that
    /// `F = dU/dc` and energy is checked for every law.
    fn potential(&self, k: f64, c: f64) -> f64;

    /// Compressions `[0, c_max)` where the law is valid; a stance that compresses the leg
    /// beyond `c_max` is outside the model. `None`: valid up to full compression.
    fn max_compression(&self) -> Option<f64> {
        None
    }

    /// The stance acceleration from the leg in Cartesian components, `(F(1 - L) / L) (X, Y)`,
    /// at the body position `(x, y)` relative to the foot.
    #[inline(always)]
    fn pull(&self, k: f64, x: f64, y: f64) -> (f64, f64) {
        let l = (x * x + y * y).sqrt();
        let s = self.force(k, 1.0 - l) / l;
        (s * x, s * y)
    }

    /// The time derivative of [`pull`](Self::pull) along the motion `(x, y, vx, vy)`:
    /// `d/dt [(F/L) X] = (F/L) X' + d(F/L)/dL L' X`, with `L' = (X X' + Y Y') / L`.
    #[inline(always)]
    fn pull_rate(&self, k: f64, s: &[f64; 4]) -> [f64; 2] {
        let l2 = s[0] * s[0] + s[1] * s[1];
        let l = l2.sqrt();
        let f = self.force(k, 1.0 - l);
        // d(F/L)/dL = (dF/dL L - F) / L^2 = -(stiffness L + F) / L^2.
        let d = -(self.stiffness(k, 1.0 - l) * l + f) / l2;
        let ld = (s[0] * s[2] + s[1] * s[3]) / l;
        let q = f / l;
        [q * s[2] + d * ld * s[0], q * s[3] + d * ld * s[1]]
    }

    /// Mechanical energy of the state `(x, y, vx, vy)` in stance: height, kinetic and stored
    /// elastic energy.
    #[inline]
    fn energy(&self, k: f64, s: &crate::model::State) -> f64 {
        s.flight_energy() + self.potential(k, 1.0 - s.leg_length())
    }
}

/// The linear spring `F = K (1 - L)`: the paper's leg.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinearSpring;

impl LegForce for LinearSpring {
    fn name(&self) -> &'static str {
        "linear"
    }

    #[inline(always)]
    fn force(&self, k: f64, c: f64) -> f64 {
        k * c.max(0.0)
    }

    #[inline(always)]
    fn stiffness(&self, k: f64, c: f64) -> f64 {
        if c > 0.0 {
            k
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn potential(&self, k: f64, c: f64) -> f64 {
        let c = c.max(0.0);
        0.5 * k * c * c
    }

    /// `K (1/L - 1) X` as `((K / L^2) X) L - K X`: the square root and the division run side
    /// by side, `K X` while they do (the evaluations of a step form one dependent chain).
    #[inline(always)]
    fn pull(&self, k: f64, x: f64, y: f64) -> (f64, f64) {
        let l2 = x * x + y * y;
        let (l, q) = (l2.sqrt(), k / l2);
        let (kx, ky) = (k * x, k * y);
        ((q * x) * l - kx, (q * y) * l - ky)
    }

    /// `d/dt [K (1/L - 1) X] = K (1/L - 1) X' - K (X.X' / L^3) X`, and the same for `Y`.
    #[inline(always)]
    fn pull_rate(&self, k: f64, s: &[f64; 4]) -> [f64; 2] {
        let l2 = s[0] * s[0] + s[1] * s[1];
        let l = l2.sqrt();
        let q = k / l - k;
        let dq = -k * (s[0] * s[2] + s[1] * s[3]) / (l2 * l);
        [q * s[2] + dq * s[0], q * s[3] + dq * s[1]]
    }

    /// `Y + (X'^2 + Y'^2)/2 + K (1 - L)^2 / 2`, exactly as [`State::energy`](crate::model::State::energy).
    #[inline]
    fn energy(&self, k: f64, s: &crate::model::State) -> f64 {
        s.energy(k)
    }
}

/// Laws for tests: the linear spring written only through its force, slope and potential
/// (the default accelerations of [`LegForce`]).
#[cfg(test)]
pub(crate) mod test_laws {
    use super::*;

    /// A law written only through `force`, `stiffness` and `potential`, to check the default
    /// `pull` and `pull_rate` against the linear spring's own expressions.
    #[derive(Debug, Clone, Copy, Default, PartialEq)]
    pub(crate) struct Plain;

    impl LegForce for Plain {
        fn name(&self) -> &'static str {
            "plain"
        }
        fn force(&self, k: f64, c: f64) -> f64 {
            LinearSpring.force(k, c)
        }
        fn stiffness(&self, k: f64, c: f64) -> f64 {
            LinearSpring.stiffness(k, c)
        }
        fn potential(&self, k: f64, c: f64) -> f64 {
            LinearSpring.potential(k, c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_laws::Plain;
    use super::*;

    #[test]
    fn the_default_accelerations_agree_with_the_linear_springs() {
        let s = [0.3, 0.9, 1.1, -0.4];
        let k = 15.5;
        let (a, b) = (Plain.pull(k, s[0], s[1]), LinearSpring.pull(k, s[0], s[1]));
        assert!(
            (a.0 - b.0).abs() < 1e-13 && (a.1 - b.1).abs() < 1e-13,
            "{a:?} {b:?}"
        );
        let (a, b) = (Plain.pull_rate(k, &s), LinearSpring.pull_rate(k, &s));
        assert!(
            (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12,
            "{a:?} {b:?}"
        );
    }

    #[test]
    fn force_is_the_slope_of_the_potential() {
        let k = 20.0;
        for c in [0.01, 0.05, 0.1, 0.2] {
            let h = 1e-6;
            let slope =
                (LinearSpring.potential(k, c + h) - LinearSpring.potential(k, c - h)) / (2.0 * h);
            assert!((slope - LinearSpring.force(k, c)).abs() < 1e-8, "{c}");
            let ds = (LinearSpring.force(k, c + h) - LinearSpring.force(k, c - h)) / (2.0 * h);
            assert!((ds - LinearSpring.stiffness(k, c)).abs() < 1e-6, "{c}");
        }
        assert_eq!(LinearSpring.force(k, -0.1), 0.0);
        assert_eq!(LinearSpring.potential(k, -0.1), 0.0);
    }
}
