//! The flight phase in closed form, (3)-(5): ballistic motion from lift-off through the apex
//! to the next touchdown, where the leg, held at the angle of attack, meets the ground.

use crate::model::{Apex, State, Touchdown};
use crate::stance::Failure;

/// The apex that follows a lift-off: height `Y_lo + Y'_lo^2 / 2`, speed `X'_lo`.
#[inline]
pub fn apex_after(lo: &State) -> Apex {
    Apex {
        height: lo.y + 0.5 * lo.vy * lo.vy,
        speed: lo.vx,
    }
}

/// Time from lift-off to the apex (dimensionless), `Y'_lo`.
#[inline]
pub fn rise_time(lo: &State) -> f64 {
    lo.vy
}

/// Time from the apex down to touchdown at angle `alpha`, `sqrt(2 (Y_a - cos(alpha)))`, or
/// `stumble` when the apex is not above the touchdown height.
#[inline]
pub fn fall_time(apex: &Apex, alpha: f64) -> Result<f64, Failure> {
    let drop = apex.height - alpha.cos();
    if drop > 0.0 {
        Ok((2.0 * drop).sqrt())
    } else {
        Err(Failure::Stumble)
    }
}

/// The touchdown that follows an apex: `V_Y = sqrt(2 (Y_a - cos(alpha)))`, `V_X` unchanged.
#[inline]
pub fn touchdown_after(apex: &Apex, alpha: f64) -> Result<Touchdown, Failure> {
    if !(apex.speed > 0.0) {
        return Err(Failure::BounceBackwards);
    }
    Ok(Touchdown::new(apex.speed, fall_time(apex, alpha)?, alpha))
}

/// Ballistic state `t` after `s` (`X'' = 0`, `Y'' = -1`).
#[inline]
pub fn ballistic(s: &State, t: f64) -> State {
    State {
        x: s.x + s.vx * t,
        y: s.y + s.vy * t - 0.5 * t * t,
        vx: s.vx,
        vy: s.vy - t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touchdown_then_apex_round_trip() {
        let td = Touchdown::new(1.6, 0.245, 0.5);
        let apex = td.apex();
        let back = touchdown_after(&apex, 0.5).unwrap();
        assert!((back.vy - 0.245).abs() < 1e-15);
        // Falling for fall_time from the apex lands exactly at the touchdown height.
        let s = State {
            x: 0.0,
            y: apex.height,
            vx: apex.speed,
            vy: 0.0,
        };
        let end = ballistic(&s, fall_time(&apex, 0.5).unwrap());
        assert!((end.y - 0.5f64.cos()).abs() < 1e-15);
        assert!((end.vy + 0.245).abs() < 1e-15);
    }

    #[test]
    fn low_apex_stumbles() {
        let apex = Apex {
            height: 0.9,
            speed: 1.0,
        };
        assert_eq!(fall_time(&apex, 0.3), Err(Failure::Stumble)); // cos 0.3 = 0.955
    }
}
