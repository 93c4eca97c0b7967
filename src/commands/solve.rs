//! `hopsim solve`: the boundary-value problem (15) and its closed-form approximations.

use crate::cli::{CliError, SolveArgs};
use anyhow::anyhow;
use hopsim::bvp;
use hopsim::model::Touchdown;
use hopsim::stance::{Dynamics, NumericalStance, Stance};

pub fn execute(a: &SolveArgs) -> Result<(), CliError> {
    for (flag, v) in [("--vx", a.vx), ("--vy", a.vy), ("--alpha", a.alpha)] {
        if !v.is_finite() {
            return Err(CliError::input(anyhow!(
                "{flag}: expected a finite number, got {v}"
            )));
        }
    }
    if !(a.vx > 0.0) {
        return Err(CliError::input(anyhow!(
            "--vx: expected a positive forward Froude number V_X, got {}",
            a.vx
        )));
    }
    if !(a.vy > 0.0) {
        return Err(CliError::input(anyhow!(
            "--vy: expected a positive downward Froude number V_Y, got {}",
            a.vy
        )));
    }
    if !(a.alpha > 0.0 && a.alpha < std::f64::consts::FRAC_PI_2) {
        return Err(CliError::input(anyhow!(
            "--alpha: expected an angle of attack in (0, pi/2) rad from the vertical, got {}",
            a.alpha
        )));
    }
    let td = Touchdown::new(a.vx, a.vy, a.alpha);
    let model = Stance::new(a.dynamics.unwrap_or_default(), NumericalStance::default());
    let r = bvp::report(&td, &model).map_err(CliError::input)?;
    if a.json {
        let bytes = hopsim::export::json_bytes(&r).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
        return Ok(());
    }
    let opt = |v: Option<f64>| {
        v.map_or("(none: theta_d <= alpha)".to_string(), |v| {
            format!("{v:.6}")
        })
    };
    println!(
        "touchdown: V_X = {}, V_Y = {}, alpha = {} rad from vertical",
        a.vx, a.vy, a.alpha
    );
    let shooting = match model.dynamics() {
        Dynamics::Numerical => "shooting".to_string(),
        d => format!("shooting, {d} stance"),
    };
    println!(
        "K*   = {:.6}   stiffness of the symmetric stance ({shooting})",
        r.k_star
    );
    println!("T*   = {:.6}   its contact time", r.t_star);
    println!("K~   = {}   approximation (22)", opt(r.k_tilde));
    println!("K~*  = {:.6}   approximation (24)", r.k_tilde_star);
    println!("T~c  = {}   approximation (19)", opt(r.t_c_tilde));
    println!(
        "lift-off: V_X = {:.9}, V_Y = {:.9}; largest compression {:.6} l0",
        r.lift_off_vx, r.lift_off_vy, r.max_compression
    );
    Ok(())
}
