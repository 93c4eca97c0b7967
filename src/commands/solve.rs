//! `hopsim solve`: the boundary-value problem (15) and its closed-form approximations.

use super::common::error::CommandError;
use anyhow::anyhow;
use hopsim::bvp;
use hopsim::export::fmt_num;
use hopsim::model::{alpha_from_horizontal_deg, Body, Touchdown};
use hopsim::stance::force::{LawError, LawParameters};
use hopsim::stance::{Dynamics, LawKind, LegLaw, NumericalStance, Stance};
use serde::Serialize;

/// The options of `hopsim solve`: the touchdown, dimensionless or in SI units.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Forward Froude number at touchdown, V_X = v_x / sqrt(g l0).
    pub vx: Option<f64>,
    /// Downward Froude number at touchdown, V_Y = v_y / sqrt(g l0) (positive when falling).
    pub vy: Option<f64>,
    /// Angle of attack from the VERTICAL, in radians (the paper's alpha).
    pub alpha: Option<f64>,
    /// SI inputs instead: body mass in kg (for k in kN/m).
    pub mass_kg: Option<f64>,
    /// SI inputs: leg length l0 in m.
    pub leg_length_m: Option<f64>,
    /// SI inputs: forward touchdown speed in m/s.
    pub vx_m_s: Option<f64>,
    /// SI inputs: downward touchdown speed in m/s (positive when falling).
    pub vy_m_s: Option<f64>,
    /// SI inputs: angle of attack in degrees from the HORIZONTAL (alpha = 90 - alpha0).
    pub alpha0_deg: Option<f64>,
    /// Stance model whose symmetric stiffness is solved for (default numerical).
    pub dynamics: Option<Dynamics>,
    /// The leg force law (default linear).
    pub law: Option<LawKind>,
    /// The segmented leg's knee angle at rest, degrees.
    pub knee_rest_deg: Option<f64>,
    /// Print JSON on stdout instead of the table.
    pub json: bool,
}

/// The touchdown from the dimensionless flags, or from the SI ones (then with the body).
fn inputs(a: &Options) -> Result<(f64, f64, f64, Option<Body>), CommandError> {
    let dimensionless = [("--vx", a.vx), ("--vy", a.vy), ("--alpha", a.alpha)];
    let si = [
        ("--mass-kg", a.mass_kg),
        ("--leg-length-m", a.leg_length_m),
        ("--vx-m-s", a.vx_m_s),
        ("--vy-m-s", a.vy_m_s),
        ("--alpha0-deg", a.alpha0_deg),
    ];
    let given = |set: &[(&'static str, Option<f64>)]| -> Vec<&'static str> {
        set.iter()
            .filter(|(_, v)| v.is_some())
            .map(|(f, _)| *f)
            .collect()
    };
    let (d, i) = (given(&dimensionless), given(&si));
    let missing = |set: &[(&'static str, Option<f64>)]| -> Vec<&'static str> {
        set.iter()
            .filter(|(_, v)| v.is_none())
            .map(|(f, _)| *f)
            .collect()
    };
    let all_finite = |set: &[(&'static str, Option<f64>)]| -> Result<(), CommandError> {
        for (flag, v) in set {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(CommandError::input(anyhow!(
                        "{flag}: expected a finite number, got {}",
                        fmt_num(*v)
                    )));
                }
            }
        }
        Ok(())
    };
    all_finite(&dimensionless)?;
    all_finite(&si)?;
    match (d.is_empty(), i.is_empty()) {
        (false, false) => Err(CommandError::input(anyhow!(
            "give either the dimensionless touchdown (--vx, --vy, --alpha) or the SI one \
             (--mass-kg, --leg-length-m, --vx-m-s, --vy-m-s, --alpha0-deg), not both: got {}",
            d.iter().chain(&i).copied().collect::<Vec<_>>().join(", ")
        ))),
        (true, true) => Err(CommandError::input(anyhow!(
            "missing touchdown: give --vx, --vy and --alpha (Froude numbers, rad from the \
             vertical), or --mass-kg, --leg-length-m, --vx-m-s, --vy-m-s and --alpha0-deg (SI, \
             deg from the horizontal)"
        ))),
        (false, true) => {
            let m = missing(&dimensionless);
            if !m.is_empty() {
                return Err(CommandError::input(anyhow!(
                    "{}: missing (the dimensionless touchdown needs --vx, --vy and --alpha)",
                    m.join(", ")
                )));
            }
            Ok((
                a.vx.unwrap_or(0.0),
                a.vy.unwrap_or(0.0),
                a.alpha.unwrap_or(0.0),
                None,
            ))
        }
        (true, false) => {
            let m = missing(&si);
            if !m.is_empty() {
                return Err(CommandError::input(anyhow!(
                    "{}: missing (the SI touchdown needs --mass-kg, --leg-length-m, --vx-m-s, \
                     --vy-m-s and --alpha0-deg)",
                    m.join(", ")
                )));
            }
            for (flag, v, what) in [
                ("--mass-kg", a.mass_kg, "a positive mass in kg"),
                (
                    "--leg-length-m",
                    a.leg_length_m,
                    "a positive leg length in m",
                ),
            ] {
                let v = v.unwrap_or(0.0);
                if !(v > 0.0) {
                    return Err(CommandError::input(anyhow!(
                        "{flag}: expected {what}, got {}",
                        fmt_num(v)
                    )));
                }
            }
            let alpha0 = a.alpha0_deg.unwrap_or(0.0);
            if !(alpha0 > 0.0 && alpha0 < 90.0) {
                return Err(CommandError::input(anyhow!(
                    "--alpha0-deg: expected an angle of attack in (0, 90) degrees from the \
                     horizontal, got {}",
                    fmt_num(alpha0)
                )));
            }
            let body = Body::new(a.mass_kg.unwrap_or(0.0), a.leg_length_m.unwrap_or(0.0));
            let (vx, vy) = (a.vx_m_s.unwrap_or(0.0), a.vy_m_s.unwrap_or(0.0));
            for (flag, v, what) in [
                ("--vx-m-s", vx, "a positive forward speed in m/s"),
                ("--vy-m-s", vy, "a positive downward speed in m/s"),
            ] {
                if !(v > 0.0) {
                    return Err(CommandError::input(anyhow!(
                        "{flag}: expected {what}, got {}",
                        fmt_num(v)
                    )));
                }
            }
            let (fx, fy) = (body.froude(vx), body.froude(vy));
            for (what, v) in [
                ("V_X", fx),
                ("V_Y", fy),
                ("sqrt(l0 / g)", body.time_scale()),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(CommandError::input(anyhow!(
                        "--leg-length-m, --vx-m-s, --vy-m-s: {what} = {} is not a finite \
                         positive number: the values are too extreme",
                        fmt_num(v)
                    )));
                }
            }
            Ok((fx, fy, alpha_from_horizontal_deg(alpha0), Some(body)))
        }
    }
}

/// `bvp::report` with the SI values of an SI touchdown: `k_kn_per_m` (K* m g / l0) and
/// `contact_time_s` (T* sqrt(l0 / g)).
#[derive(Serialize)]
struct SiReport<'a> {
    #[serde(flatten)]
    report: &'a bvp::BvpReport,
    mass_kg: f64,
    leg_length_m: f64,
    gravity_m_s2: f64,
    alpha0_deg: f64,
    k_kn_per_m: f64,
    contact_time_s: f64,
}

/// The leg force law of `--law` and `--knee-rest-deg`.
fn leg_law(a: &Options) -> Result<LegLaw, CommandError> {
    let kind = a.law.unwrap_or_default();
    if matches!(kind, LawKind::Daslip | LawKind::Damped) {
        return Err(CommandError::input(anyhow!(
            "--law {kind}: solve finds the stiffness of the symmetric stance of an elastic leg; \
             a leg that loses or gains energy has no symmetric stance (run its scenario with \
             hopsim run or hopsim fixed-points)"
        )));
    }
    let params = LawParameters {
        knee_rest_deg: a.knee_rest_deg,
        ..LawParameters::default()
    };
    LegLaw::with_parameters(kind, &params).map_err(|e| {
        CommandError::input(match e {
            LawError::Stray { law, .. } => {
                anyhow!("--knee-rest-deg: applies only to --law segmented (the law is \"{law}\")")
            }
            LawError::Knee(e) => anyhow!("--knee-rest-deg: {e}"),
            // The command line takes no table.
            LawError::Missing(_)
            | LawError::Table(_)
            | LawError::Daslip(_)
            | LawError::Damped(_) => anyhow!(
                "--law table: a force table is given in a scenario (leg.force_table); solve it \
                 with leg.stiffness = \"symmetric\" and hopsim run"
            ),
        })
    })
}

/// Solves the boundary-value problem and prints its solution with the approximations.
pub fn execute(a: Options) -> Result<(), CommandError> {
    let (a_vx, a_vy, a_alpha, body) = inputs(&a)?;
    if !(a_vx > 0.0) {
        return Err(CommandError::input(anyhow!(
            "--vx: expected a positive forward Froude number V_X, got {}",
            fmt_num(a_vx)
        )));
    }
    if !(a_vy > 0.0) {
        return Err(CommandError::input(anyhow!(
            "--vy: expected a positive downward Froude number V_Y, got {}",
            fmt_num(a_vy)
        )));
    }
    if !(a_alpha > 0.0 && a_alpha < std::f64::consts::FRAC_PI_2) {
        return Err(CommandError::input(anyhow!(
            "--alpha: expected an angle of attack in (0, pi/2) rad from the vertical, got {}",
            fmt_num(a_alpha)
        )));
    }
    let td = Touchdown::new(a_vx, a_vy, a_alpha);
    let law = leg_law(&a)?;
    let dynamics = a.dynamics.unwrap_or_default();
    if !law.is_linear() && !dynamics.integrates() {
        return Err(CommandError::input(anyhow!(
            "--dynamics {dynamics}: the closed-form stances are derived for the linear leg only, \
             and --law is \"{}\": use --dynamics numerical",
            law.name()
        )));
    }
    let model = Stance::new(
        dynamics,
        NumericalStance {
            law,
            ..NumericalStance::default()
        },
    );
    let mut r = bvp::report(&td, &model).map_err(CommandError::input)?;
    if !law.is_linear() {
        // The paper's closed forms are those of the linear leg.
        r.k_tilde = None;
        r.k_tilde_star = f64::NAN;
        r.t_c_tilde = None;
    }
    let si = body.map(|b| SiReport {
        report: &r,
        mass_kg: b.mass_kg,
        leg_length_m: b.leg_length_m,
        gravity_m_s2: b.gravity_m_s2,
        alpha0_deg: a.alpha0_deg.unwrap_or(0.0),
        k_kn_per_m: b.physical_stiffness(r.k_star) / 1000.0,
        contact_time_s: r.t_star * b.time_scale(),
    });
    if a.json {
        let bytes = match &si {
            Some(si) => hopsim::export::json_bytes(si),
            None => hopsim::export::json_bytes(&r),
        }
        .map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
        return Ok(());
    }
    let opt = |v: Option<f64>| {
        v.map_or("(none: theta_d <= alpha)".to_string(), |v| {
            format!("{v:.6}")
        })
    };
    if let Some(si) = &si {
        println!(
            "body: {} kg, leg {} m, g = {} m/s^2; touchdown {} m/s forward, {} m/s down, alpha0 = {} deg from horizontal",
            si.mass_kg, si.leg_length_m, si.gravity_m_s2,
            a.vx_m_s.unwrap_or(0.0), a.vy_m_s.unwrap_or(0.0), si.alpha0_deg
        );
    }
    println!(
        "touchdown: V_X = {}, V_Y = {}, alpha = {} rad from vertical",
        a_vx, a_vy, a_alpha
    );
    let shooting = match model.dynamics() {
        d if d == Dynamics::reference() => "shooting".to_string(),
        d => format!("shooting, {d} stance"),
    };
    println!(
        "K*   = {:.6}   stiffness of the symmetric stance ({shooting})",
        r.k_star
    );
    println!("T*   = {:.6}   its contact time", r.t_star);
    if let Some(si) = &si {
        println!("k*   = {:.6} kN/m   K* m g / l0", si.k_kn_per_m);
        println!("t_c* = {:.6} s   T* sqrt(l0 / g)", si.contact_time_s);
    }
    if law.is_linear() {
        println!("K~   = {}   approximation (22)", opt(r.k_tilde));
        println!("K~*  = {:.6}   approximation (24)", r.k_tilde_star);
        println!("T~c  = {}   approximation (19)", opt(r.t_c_tilde));
    } else {
        println!(
            "leg: {} (K* is its secant stiffness at 10 % compression; the paper's approximations are the linear leg's)",
            law.describe().unwrap_or_default()
        );
    }
    println!(
        "lift-off: V_X = {:.9}, V_Y = {:.9}; largest compression {:.6} l0",
        r.lift_off_vx, r.lift_off_vy, r.max_compression
    );
    Ok(())
}
