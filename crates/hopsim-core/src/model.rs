//! Physical parameters of the spring-mass model, their dimensionless form, and the
//! conversions between the two (lengths in `l0`, time in `sqrt(l0/g)`, speeds in `sqrt(g l0)`).

use serde::{Deserialize, Serialize};

/// Gravity used when a scenario does not give one, in m/s^2.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The runner's body: a point mass on a massless leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Mass `m`, in kg.
    pub mass_kg: f64,
    /// Rest length of the leg `l0`, in m.
    pub leg_length_m: f64,
    /// Gravitational acceleration `g`, in m/s^2.
    pub gravity_m_s2: f64,
}

impl Body {
    /// A body with standard gravity.
    #[inline]
    pub fn new(mass_kg: f64, leg_length_m: f64) -> Self {
        Self {
            mass_kg,
            leg_length_m,
            gravity_m_s2: STANDARD_GRAVITY,
        }
    }

    /// Unit of time, `sqrt(l0/g)` in s.
    #[inline]
    pub fn time_scale(&self) -> f64 {
        (self.leg_length_m / self.gravity_m_s2).sqrt()
    }

    /// Unit of speed, `sqrt(g l0)` in m/s (a speed divided by it is a Froude number).
    #[inline]
    pub fn speed_scale(&self) -> f64 {
        (self.gravity_m_s2 * self.leg_length_m).sqrt()
    }

    /// Unit of force, the body weight `m g` in N.
    #[inline]
    pub fn force_scale(&self) -> f64 {
        self.mass_kg * self.gravity_m_s2
    }

    /// Unit of energy, `m g l0` in J.
    #[inline]
    pub fn energy_scale(&self) -> f64 {
        self.mass_kg * self.gravity_m_s2 * self.leg_length_m
    }

    /// Dimensionless stiffness `K = k l0 / (m g)` of a leg of stiffness `k` in N/m.
    #[inline]
    pub fn dimensionless_stiffness(&self, k_n_per_m: f64) -> f64 {
        k_n_per_m * self.leg_length_m / self.force_scale()
    }

    /// Physical stiffness `k` in N/m of a dimensionless stiffness `K`.
    #[inline]
    pub fn physical_stiffness(&self, big_k: f64) -> f64 {
        big_k * self.force_scale() / self.leg_length_m
    }

    /// Froude number of a speed in m/s.
    #[inline]
    pub fn froude(&self, speed_m_s: f64) -> f64 {
        speed_m_s / self.speed_scale()
    }

    /// Dimensionless energy `e = E / (m g l0)` of an apex at `height_m` with forward speed `speed_m_s`.
    #[inline]
    pub fn apex_energy(&self, height_m: f64, speed_m_s: f64) -> f64 {
        Apex {
            height: height_m / self.leg_length_m,
            speed: self.froude(speed_m_s),
        }
        .energy()
    }
}

/// Angle of attack measured from the vertical (the paper's `alpha`), in radians, from one
/// measured from the horizontal (Seyfarth et al.'s `alpha0`), in degrees.
#[inline]
pub fn alpha_from_horizontal_deg(alpha0_deg: f64) -> f64 {
    (90.0 - alpha0_deg).to_radians()
}

/// Angle of attack from the horizontal in degrees, from the paper's `alpha` (from vertical, rad).
#[inline]
pub fn alpha0_deg_from_vertical(alpha_rad: f64) -> f64 {
    90.0 - alpha_rad.to_degrees()
}

/// Dimensionless Cartesian state of the mass: position relative to the foot (in stance) or to
/// the last foot point (in flight), and velocity. `y` is the height above the ground.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct State {
    /// Forward position.
    pub x: f64,
    /// Height.
    pub y: f64,
    /// Forward velocity.
    pub vx: f64,
    /// Vertical velocity, positive upward.
    pub vy: f64,
}

impl State {
    /// Leg length `L = sqrt(x^2 + y^2)` (meaningful in stance).
    #[inline]
    pub fn leg_length(&self) -> f64 {
        self.x.hypot(self.y)
    }

    /// Leg angle from the vertical, `theta = atan2(x, y)` (negative before mid-stance).
    #[inline]
    pub fn leg_angle(&self) -> f64 {
        self.x.atan2(self.y)
    }

    /// Rate of change of the leg length, `L'`.
    #[inline]
    pub fn leg_rate(&self) -> f64 {
        (self.x * self.vx + self.y * self.vy) / self.leg_length()
    }

    /// Rate of change of the leg angle, `theta'`.
    #[inline]
    pub fn angle_rate(&self) -> f64 {
        (self.y * self.vx - self.x * self.vy) / (self.x * self.x + self.y * self.y)
    }

    /// Dimensionless mechanical energy with a leg of stiffness `k` in contact:
    /// `e = Y + (X'^2 + Y'^2)/2 + K (1 - L)^2 / 2` (the spring term only while compressed).
    #[inline]
    pub fn energy(&self, big_k: f64) -> f64 {
        let c = (1.0 - self.leg_length()).max(0.0);
        self.y + 0.5 * (self.vx * self.vx + self.vy * self.vy) + 0.5 * big_k * c * c
    }

    /// Energy in flight (no spring term).
    #[inline]
    pub fn flight_energy(&self) -> f64 {
        self.y + 0.5 * (self.vx * self.vx + self.vy * self.vy)
    }
}

/// The state at touchdown in the paper's variables (7): forward Froude number `V_X`, downward
/// Froude number `V_Y` (positive when falling) and the angle of attack `alpha` from the vertical.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Touchdown {
    /// Forward Froude number `V_X`.
    pub vx: f64,
    /// Downward Froude number `V_Y` (positive when falling).
    pub vy: f64,
    /// Angle of attack from the vertical, rad.
    pub alpha: f64,
}

impl Touchdown {
    /// The touchdown `(V_X, V_Y, alpha)`.
    #[inline]
    pub fn new(vx: f64, vy: f64, alpha: f64) -> Self {
        Self { vx, vy, alpha }
    }

    /// Angular velocity at touchdown, `theta_d = V_X cos(alpha) - V_Y sin(alpha)` (13).
    #[inline]
    pub fn theta_d(&self) -> f64 {
        self.vx * self.alpha.cos() - self.vy * self.alpha.sin()
    }

    /// Shortening speed at touchdown, `L_d = V_X sin(alpha) + V_Y cos(alpha)` (13); `L'(0) = -L_d`.
    #[inline]
    pub fn l_d(&self) -> f64 {
        self.vx * self.alpha.sin() + self.vy * self.alpha.cos()
    }

    /// The Cartesian state at touchdown, foot at the origin: `X = -sin(alpha)`, `Y = cos(alpha)`.
    #[inline]
    pub fn state(&self) -> State {
        State {
            x: -self.alpha.sin(),
            y: self.alpha.cos(),
            vx: self.vx,
            vy: -self.vy,
        }
    }

    /// The apex that this touchdown falls from: height `cos(alpha) + V_Y^2/2`, speed `V_X`.
    #[inline]
    pub fn apex(&self) -> Apex {
        Apex {
            height: self.alpha.cos() + 0.5 * self.vy * self.vy,
            speed: self.vx,
        }
    }
}

/// Dimensionless apex state: height `Y_a` and forward speed `V_X` (vertical speed is zero).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Apex {
    /// Height `Y_a` (units of `l0`).
    pub height: f64,
    /// Forward speed `V_X` (Froude number).
    pub speed: f64,
}

impl Apex {
    /// System energy `e = Y_a + V_X^2 / 2`.
    #[inline]
    pub fn energy(&self) -> f64 {
        self.height + 0.5 * self.speed * self.speed
    }

    /// The apex at height `y` on the energy level `e`: `V_X = sqrt(2 (e - y))`.
    /// `None` when `y >= e` (no forward speed is left).
    #[inline]
    pub fn at_energy(y: f64, e: f64) -> Option<Apex> {
        let v2 = 2.0 * (e - y);
        (v2 > 0.0).then(|| Apex {
            height: y,
            speed: v2.sqrt(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seyfarth_stiffness_is_25_48() {
        // The notes' example: m = 80 kg, l0 = 1 m, k = 20 kN/m gives K = 25.48.
        let body = Body::new(80.0, 1.0);
        let k = body.dimensionless_stiffness(20_000.0);
        assert!((k - 25.484).abs() < 1e-3, "K = {k}");
        assert!((body.physical_stiffness(k) - 20_000.0).abs() < 1e-9);
    }

    #[test]
    fn angle_references_convert_both_ways() {
        let a = alpha_from_horizontal_deg(68.0);
        assert!((a - 22f64.to_radians()).abs() < 1e-15);
        assert!((alpha0_deg_from_vertical(a) - 68.0).abs() < 1e-12);
    }

    #[test]
    fn touchdown_polar_rates_match_equation_13() {
        let td = Touchdown::new(1.6, 0.245, 0.5);
        let s = td.state();
        assert!((s.leg_length() - 1.0).abs() < 1e-15);
        assert!((s.leg_angle() + 0.5).abs() < 1e-15);
        assert!((s.angle_rate() - td.theta_d()).abs() < 1e-14);
        assert!((s.leg_rate() + td.l_d()).abs() < 1e-14);
    }
}

crate::choice! {
    /// Why a step ended without reaching the next apex. A fall is a result, not an error: it is
    /// data in runs and sweeps (it also implements [`std::error::Error`] for `?` in callers that
    /// treat it as one).
    pub enum Failure: "failure" {
        /// The apex is at or below touchdown height (`Y_a <= cos(alpha)`): the leg cannot be placed.
        Stumble = "stumble": "the apex is at or below the touchdown height: the leg cannot be placed",
        /// The body reaches the ground in stance (`Y <= 0`, the leg rotated past horizontal).
        Fall = "fall": "the body reaches the ground in stance",
        /// The leg never returns to its rest length within the stance time bound.
        NoLiftOff = "no_lift_off": "the leg never returns to its rest length within the stance time bound",
        /// Lift-off with `Y' <= 0`: there is no flight phase.
        NoFlight = "no_flight": "lift-off without upward speed: no flight phase",
        /// Lift-off with `X' <= 0`: the runner bounces backwards.
        BounceBackwards = "bounce_backwards": "lift-off without forward speed: the runner bounces backwards",
        /// The integrator could not continue (step-size underflow).
        IntegrationFailed = "integration_failed": "the integrator could not continue (step-size underflow)",
        /// The segmented leg's knee folds flat (knee angle near zero): the leg collapses.
        KneeFolded = "knee_folded": "the segmented leg's knee folds flat: the leg collapses under the load",
        /// The leg is compressed beyond the last point of its measured force table.
        BeyondForceTable = "beyond_force_table": "the leg is compressed beyond the last point of its force table",
        /// The forward speed reverses (the bipedal model): the body falls back.
        FallBackwards = "fall_backwards": "the forward speed reverses: the body falls back",
        /// A step of the bipedal model never reaches its Poincare section.
        NoSection = "no_section": "the step never reaches its Poincare section (the vertical leg orientation)",
    }
}

impl std::error::Error for Failure {}

/// The leg: dimensionless stiffness `K` and angle of attack `alpha` (from vertical, rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Leg {
    /// Dimensionless stiffness `K = k l0 / (m g)`.
    pub k: f64,
    /// Angle of attack from the vertical, rad.
    pub alpha: f64,
}
