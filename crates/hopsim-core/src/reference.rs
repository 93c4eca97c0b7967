//! Reference cases from the literature, shared by the tests, the benchmarks and the examples:
//! the Seyfarth et al. (2002) runner, the paper's section 4 example (McMahon & Cheng) and
//! vibly's guinea fowl with the damper-actuator leg.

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

/// vibly's first guinea-fowl fit (Heim, Millard, Le Mouel & Badri-Sproewitz 2020): 1.3667 kg,
/// virtual leg 0.215689 m, landing angle 0.596013 rad from the vertical, apex 0.19611 m at
/// 2.662274 m/s, K* = 13.5193781654 (the stiffness for which that apex is periodic, as
/// `scenarios/guineafowl_daslip.toml` gives it).
pub fn guineafowl() -> Setting {
    let body = Body {
        mass_kg: 1.3667,
        leg_length_m: 0.215689,
        gravity_m_s2: 9.81,
    };
    Setting {
        body,
        leg: Leg {
            k: 13.519378165433434,
            alpha: 0.596013,
        },
        start: Apex {
            height: 0.19611 / body.leg_length_m,
            speed: body.froude(2.662274),
        },
    }
}

/// The numerical stance of [`guineafowl`] with the damper-actuator leg (actuator 10 % of the
/// leg) of damping `damping_s` seconds, its nominal gait the setting's start apex.
pub fn guineafowl_daslip(damping_s: f64) -> crate::stance::NumericalStance {
    let s = guineafowl();
    let law = crate::stance::DaslipLeg::new(
        0.1,
        damping_s / s.body.time_scale(),
        crate::stance::NominalGait {
            k: s.leg.k,
            alpha: s.leg.alpha,
            apex: s.start,
        },
    )
    .expect("the guinea fowl's daslip leg");
    crate::stance::NumericalStance {
        law: law.into(),
        ..crate::stance::NumericalStance::default()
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
