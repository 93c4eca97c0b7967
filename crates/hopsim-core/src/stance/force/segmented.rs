//! The segmented leg: two equal massless segments joined by a knee with a torsion spring
//! (Rummel & Seyfarth 2008; the parametrisation of vibly's `nslip`).
//!
//! With the rest leg length `l0 = 1` at the rest knee angle `beta0`, each segment is
//! `l1 = 1 / sqrt(2 (1 - cos beta0))`; the knee angle `beta` follows from
//! `L^2 = 2 l1^2 (1 - cos beta)`, that is `L = 2 l1 sin(beta / 2)`. The knee torque is
//! `tau = c (beta0 - beta)` and, by virtual work (`F dL = -tau d(beta0 - beta)`), the leg
//! force is `F = tau / (dL/dbeta) = c (beta0 - beta) / (l1 cos(beta / 2))`
//! (`= c (beta0 - beta) L / (l1^2 sin beta)`). The knee stiffness `c` is chosen so that the
//! leg force at 10 % compression is that of the linear leg of stiffness `K`:
//! `F(L = 0.9) = 0.1 K`. The stored energy is `c (beta0 - beta)^2 / 2`.

use super::LegForce;
use crate::model::Failure;

/// The default rest knee angle, degrees.
pub const DEFAULT_KNEE_REST_DEG: f64 = 170.0;

/// The compression at which the stiffness `K` is the leg's secant stiffness.
const SECANT_COMPRESSION: f64 = 0.1;

/// The knee angle below which the knee has folded flat (the segments nearly on each other),
/// degrees: a stance that bends the knee further is the failure [`Failure::KneeFolded`].
pub const KNEE_FOLDED_DEG: f64 = 10.0;

/// A segmented leg with the rest knee angle `beta0`, its segment length and the knee
/// stiffness per unit `K`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "KneeRest", try_from = "KneeRest")]
pub struct SegmentedLeg {
    /// Rest knee angle `beta0`, radians, in `(0, pi)`.
    knee_rest: f64,
    /// Segment length `l1 = l2`, in rest leg lengths.
    segment: f64,
    /// Knee stiffness `c / K` (torque per radian per unit `K`, dimensionless).
    torque_per_k: f64,
    /// `1 / (2 l1)`.
    half_inverse: f64,
    /// The squared leg length at the folded knee angle [`KNEE_FOLDED_DEG`].
    folded_l2: f64,
}

/// Why a rest knee angle is not one of a segmented leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KneeAngleError(pub f64);

impl std::fmt::Display for KneeAngleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the knee must be bent at rest: an angle between 0 and 180 degrees (exclusive), \
             got {} degrees; at 180 the straight knee has no lever to compress the leg",
            crate::text::fmt_num(self.0.to_degrees())
        )
    }
}

impl std::error::Error for KneeAngleError {}

impl SegmentedLeg {
    /// The leg with the rest knee angle `knee_rest` (radians), which must lie in `(0, pi)`
    /// strictly: at `pi` the knee is straight and the leg cannot be compressed by the
    /// torque.
    pub fn new(knee_rest: f64) -> Result<SegmentedLeg, KneeAngleError> {
        if !(knee_rest > 0.0 && knee_rest < std::f64::consts::PI) {
            return Err(KneeAngleError(knee_rest));
        }
        let segment = 1.0 / (2.0 * (1.0 - knee_rest.cos())).sqrt();
        let mut leg = SegmentedLeg {
            knee_rest,
            segment,
            torque_per_k: 1.0,
            half_inverse: 0.5 / segment,
            folded_l2: (2.0 * segment * (0.5 * KNEE_FOLDED_DEG.to_radians()).sin()).powi(2),
        };
        // c so that F(0.9) = 0.1 K: the force of the unit torque spring at 0.9, scaled.
        let l = 1.0 - SECANT_COMPRESSION;
        leg.torque_per_k = SECANT_COMPRESSION / leg.force_at(1.0, l);
        Ok(leg)
    }

    /// The leg with the rest knee angle `degrees`.
    pub fn from_degrees(degrees: f64) -> Result<SegmentedLeg, KneeAngleError> {
        SegmentedLeg::new(degrees.to_radians())
    }

    /// The rest knee angle `beta0`, radians.
    #[inline]
    pub fn knee_rest(&self) -> f64 {
        self.knee_rest
    }

    /// The segment length `l1 = l2`, in rest leg lengths.
    #[inline]
    pub fn segment(&self) -> f64 {
        self.segment
    }

    /// The knee stiffness `c` at leg stiffness `k` (torque per radian, in `m g l0`).
    #[inline]
    pub fn knee_stiffness(&self, k: f64) -> f64 {
        k * self.torque_per_k
    }

    /// The knee angle at leg length `l` (radians): `2 asin(L / (2 l1))`.
    #[inline]
    pub fn knee_angle(&self, l: f64) -> f64 {
        2.0 * (l / (2.0 * self.segment)).clamp(0.0, 1.0).asin()
    }

    /// `sin(beta / 2)`, `cos(beta / 2)` and `beta0 - beta` at leg length `l`, the sine kept
    /// below one (the knee straight).
    #[inline(always)]
    fn angles(&self, l: f64) -> (f64, f64, f64) {
        let s = (l * self.half_inverse).clamp(0.0, 1.0 - 1e-15);
        (s, (1.0 - s * s).sqrt(), self.knee_rest - 2.0 * s.asin())
    }

    /// The leg force and `dF/dL` at leg length `l`, continued smoothly beyond the rest length
    /// (where the stance has ended; the integrator's trial stages may look there):
    /// `F = c (beta0 - beta) / (l1 cos(beta/2))` and `dF/dL = dF/dbeta / (dL/dbeta)` with
    /// `dL/dbeta = l1 cos(beta/2)`, `dF/dbeta = c/l1 [-cos(b/2) + (beta0 - b) sin(b/2) / 2] /
    /// cos^2(b/2)`.
    #[inline(always)]
    fn force_and_slope(&self, k: f64, l: f64) -> (f64, f64) {
        let (s, cb, d) = self.angles(l);
        let q = k * self.torque_per_k / (self.segment * cb);
        (q * d, q * (0.5 * d * s - cb) / (self.segment * cb * cb))
    }

    /// The leg force at leg length `l` ([`force_and_slope`](Self::force_and_slope)).
    #[inline(always)]
    fn force_at(&self, k: f64, l: f64) -> f64 {
        let (_, cb, d) = self.angles(l);
        k * self.torque_per_k * d / (self.segment * cb)
    }
}

/// The serialised form of a segmented leg: its one parameter.
#[derive(serde::Serialize, serde::Deserialize)]
struct KneeRest {
    knee_rest_rad: f64,
}

impl From<SegmentedLeg> for KneeRest {
    fn from(leg: SegmentedLeg) -> Self {
        KneeRest {
            knee_rest_rad: leg.knee_rest,
        }
    }
}

impl TryFrom<KneeRest> for SegmentedLeg {
    type Error = KneeAngleError;
    fn try_from(k: KneeRest) -> Result<Self, KneeAngleError> {
        SegmentedLeg::new(k.knee_rest_rad)
    }
}

impl Default for SegmentedLeg {
    /// The leg with the rest knee angle of 170 degrees.
    fn default() -> Self {
        SegmentedLeg::from_degrees(DEFAULT_KNEE_REST_DEG).expect("170 degrees is a bent knee")
    }
}

impl LegForce for SegmentedLeg {
    fn name(&self) -> &'static str {
        "segmented"
    }

    #[inline]
    fn force(&self, k: f64, c: f64) -> f64 {
        if c > 0.0 {
            self.force_at(k, 1.0 - c)
        } else {
            0.0
        }
    }

    #[inline]
    fn stiffness(&self, k: f64, c: f64) -> f64 {
        if c > 0.0 {
            -self.force_and_slope(k, 1.0 - c).1
        } else {
            0.0
        }
    }

    #[inline]
    fn potential(&self, k: f64, c: f64) -> f64 {
        if c > 0.0 {
            let d = self.knee_rest - self.knee_angle(1.0 - c);
            0.5 * k * self.torque_per_k * d * d
        } else {
            0.0
        }
    }

    /// The slope at rest, the stiffest of the stance: the knee is nearly straight there.
    #[inline(always)]
    fn stiffness_scale(&self, k: f64) -> f64 {
        -self.force_and_slope(k, 1.0).1
    }

    #[inline(always)]
    fn limit(&self, l2: f64) -> Option<Failure> {
        (l2 < self.folded_l2).then_some(Failure::KneeFolded)
    }

    #[inline]
    fn joint_angle(&self, c: f64) -> Option<f64> {
        Some(self.knee_angle(1.0 - c.max(0.0)))
    }

    #[inline(always)]
    fn force_at_length(&self, k: f64, l: f64) -> f64 {
        self.force_at(k, l)
    }

    #[inline(always)]
    fn force_and_slope_at_length(&self, k: f64, l: f64) -> (f64, f64) {
        self.force_and_slope(k, l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_secant_stiffness_at_ten_percent_is_k_and_the_rest_length_is_one() {
        for deg in [120.0, 150.0, 170.0, 178.0] {
            let leg = SegmentedLeg::from_degrees(deg).unwrap();
            assert!((leg.force(25.0, 0.1) - 2.5).abs() < 1e-13, "{deg}");
            assert!(
                (leg.knee_angle(1.0) - leg.knee_rest()).abs() < 1e-12,
                "{deg}"
            );
            assert_eq!(leg.force(25.0, 0.0), 0.0);
            assert_eq!(leg.force(25.0, -0.1), 0.0);
        }
        for bad in [0.0, 180.0, 190.0, -10.0, f64::NAN] {
            assert!(SegmentedLeg::from_degrees(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn force_and_stiffness_are_the_slopes_of_the_potential() {
        let leg = SegmentedLeg::default();
        let k = 25.5;
        for c in [0.02, 0.1, 0.25, 0.5, 0.8] {
            let h = 1e-6;
            let slope = (leg.potential(k, c + h) - leg.potential(k, c - h)) / (2.0 * h);
            assert!((slope - leg.force(k, c)).abs() < 1e-7 * k, "{c}");
            let ds = (leg.force(k, c + h) - leg.force(k, c - h)) / (2.0 * h);
            assert!((ds - leg.stiffness(k, c)).abs() < 1e-6 * k, "{c}: {ds}");
        }
    }

    /// The leg softens under load: stiff near rest (the knee nearly straight), softer at
    /// larger compressions, its force bounded by `c beta0 / l1` at full compression.
    #[test]
    fn the_leg_is_stiff_near_rest_and_soft_when_bent() {
        let leg = SegmentedLeg::default();
        let k = 20.0;
        assert!(leg.stiffness(k, 1e-4) > 10.0 * k);
        assert!(leg.stiffness(k, 0.2) < k);
        let full = leg.knee_stiffness(k) * leg.knee_rest() / leg.segment();
        assert!((leg.force(k, 1.0) - full).abs() < 1e-12 * full);
        assert!(leg.force(k, 0.999) < full);
        assert_eq!(leg.limit(1e-7), Some(Failure::KneeFolded));
        let folded = 2.0 * leg.segment() * 5f64.to_radians().sin();
        assert_eq!(
            leg.limit((0.99 * folded).powi(2)),
            Some(Failure::KneeFolded)
        );
        assert_eq!(leg.limit((1.01 * folded).powi(2)), None);
        assert_eq!(leg.limit(0.5), None);
    }
}
