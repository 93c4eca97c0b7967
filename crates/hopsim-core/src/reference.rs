//! Reference cases from the literature, shared by the tests, the benchmarks and the examples:
//! the Seyfarth et al. (2002) runner and the paper's section 4 example (McMahon & Cheng).

use crate::model::{alpha_from_horizontal_deg, Apex, Body, Touchdown};
use crate::sim::Leg;

/// A runner, a leg and a start apex (dimensionless leg and apex).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setting {
    /// The runner.
    pub body: Body,
    /// The leg (dimensionless).
    pub leg: Leg,
    /// The start apex (dimensionless).
    pub start: Apex,
}

impl Setting {
    /// The system energy `e` of the start apex (dimensionless).
    pub fn energy(&self) -> f64 {
        self.start.energy()
    }
}

/// Seyfarth, Geyer, Guenther & Blickhan (2002), "A movement criterion for running": 80 kg,
/// l0 = 1 m, g = 9.81 m/s^2, k = 20 kN/m (K = 25.48), alpha0 = 68 deg from the horizontal,
/// start apex 1 m high at 5 m/s. Inside the stable region of the numerical dynamics.
pub fn seyfarth2002() -> Setting {
    let body = Body::new(80.0, 1.0);
    Setting {
        body,
        leg: Leg {
            k: body.dimensionless_stiffness(20_000.0),
            alpha: alpha_from_horizontal_deg(68.0),
        },
        start: Apex {
            height: 1.0,
            speed: body.froude(5.0),
        },
    }
}

/// The paper's section 4 example (McMahon & Cheng's runner): `V_X = 1.60`, `V_Y = 0.245`,
/// `alpha = 0.50` rad from the vertical.
pub const MCMAHON_CHENG: Touchdown = Touchdown {
    vx: 1.60,
    vy: 0.245,
    alpha: 0.50,
};

/// The published solution of [`MCMAHON_CHENG`]: `K* = 15.493`, `T* = 0.622`.
pub const MCMAHON_CHENG_K_STAR: f64 = 15.493;
/// The published `T*` of [`MCMAHON_CHENG`].
pub const MCMAHON_CHENG_T_STAR: f64 = 0.622;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seyfarth_setting_in_dimensionless_form() {
        let s = seyfarth2002();
        assert!((s.leg.k - 25.4842).abs() < 1e-4);
        assert!((s.leg.alpha - 22f64.to_radians()).abs() < 1e-15);
        assert!((s.start.speed - 5.0 / 9.81f64.sqrt()).abs() < 1e-15);
        assert!((s.energy() - (1.0 + 12.5 / 9.81)).abs() < 1e-14);
    }
}
