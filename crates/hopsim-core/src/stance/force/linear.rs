//! The linear spring leg `F = K (1 - L)`: the paper's leg, and the default law.

use super::LegForce;

/// The linear spring `F = K (1 - L)`: the paper's leg.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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
    use super::super::LegForce;
    use super::LinearSpring;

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
