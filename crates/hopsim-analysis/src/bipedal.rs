//! Analyses of the bipedal model on its Poincare sections: the fixed points of the return map
//! (walking and grounded running at the VLO, running at the apex) with the eigenvalues of its
//! Jacobian, charts of them over a grid of models, the map as a family in a parameter for
//! continuation ([`Map2`]), and the basin of a fixed point on the VLO section.
//!
//! The search scans the symmetric VLO states `(y, 0)` on the energy level for sign changes of
//! `y' - y` and of `vy'` and starts Newton's method on `N(x) - x = 0` from each; the Jacobian
//! is a central difference of the map integrated at tolerance 1e-12. A fixed point whose step
//! has a flight phase is a running gait: it is given at the apex of that flight, with the
//! Jacobian of the full-state apex map `(Y_a, V_X)`, one of whose eigenvalues is 1 (a change of
//! energy is kept: *neutral*). A fixed point is stable when every eigenvalue that is not
//! neutral lies inside the unit circle.

use crate::apex::continuation2d::Map2;
use crate::apex::sweep::Progress;
use hopsim_core::bipedal::{Biped, BipedSettings, BipedStep, Gait, Section, SectionMap};
use hopsim_core::integrate::Tolerances;
use hopsim_core::model::Failure;
use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

/// Settings of the fixed-point search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SearchOptions {
    /// VLO heights scanned for seeds (default 48, from 0.7 to 1 leg length).
    pub scan: usize,
    /// Lowest VLO height scanned, leg lengths (default 0.7).
    pub lowest: f64,
    /// Step of the Jacobian's central differences (default 1e-5).
    pub step: f64,
    /// Newton stops when `|N(x) - x| <= tolerance` (max norm; default 1e-11).
    pub tolerance: f64,
    /// Most Newton iterations (default 30).
    pub max_iterations: usize,
    /// An eigenvalue within this of 1 is neutral (apex section only; default 1e-5).
    pub neutral_tolerance: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            scan: 48,
            lowest: 0.7,
            step: 1e-5,
            tolerance: 1e-11,
            max_iterations: 30,
            neutral_tolerance: 1e-5,
        }
    }
}

/// The model with the tolerances of the fixed-point analysis (1e-12).
pub fn precise(b: &Biped) -> Biped {
    b.with_settings(BipedSettings {
        tolerances: Tolerances {
            rtol: 1e-12,
            atol: 1e-12,
        },
        ..b.settings
    })
}

/// The model for return maps: [`precise`], the force peaks taken at the accepted steps only
/// (a map needs the next state, not the peaks).
pub fn for_maps(b: &Biped) -> Biped {
    let p = precise(b);
    p.with_settings(BipedSettings {
        exact_peaks: false,
        ..p.settings
    })
}

/// A periodic gait: a fixed point of the return map on its section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BipedFixedPoint {
    /// The section it is given on.
    pub section: Section,
    /// Height, leg lengths.
    pub height: f64,
    /// Vertical speed (zero at an apex).
    pub vertical_speed: f64,
    /// Forward speed.
    pub forward_speed: f64,
    /// The VLO state `(height, vertical speed)` of the gait.
    pub vlo: [f64; 2],
    /// The Jacobian on the section (rows and columns in the section's state).
    pub jacobian: [[f64; 2]; 2],
    /// The eigenvalues as `[re, im]`, largest modulus first.
    pub eigenvalues: [[f64; 2]; 2],
    /// Which eigenvalue is neutral (within its tolerance of 1), if one is.
    pub neutral: Option<usize>,
    /// The largest modulus of the eigenvalues that are not neutral.
    pub spectral_radius: f64,
    /// Every eigenvalue that is not neutral lies inside the unit circle.
    pub stable: bool,
    /// The gait.
    pub gait: Gait,
    /// Step length (foot to foot), leg lengths.
    pub step_length: f64,
    /// Duration of a step.
    pub step_time: f64,
    /// Mean forward speed.
    pub mean_speed: f64,
    /// Time in single support per step.
    pub single_support: f64,
    /// Time in double support per step.
    pub double_support: f64,
    /// Time in flight per step.
    pub flight: f64,
    /// Largest leg force, body weights.
    pub peak_force: f64,
    /// `|N(x) - x|` at the fixed point.
    pub residual: f64,
}

/// The eigenvalues of `j` as `[re, im]`, largest modulus first.
pub fn eigenvalues(j: &Matrix2<f64>) -> [[f64; 2]; 2] {
    let ev = j.complex_eigenvalues();
    let mut e = [[ev[0].re, ev[0].im], [ev[1].re, ev[1].im]];
    if e[1][0].hypot(e[1][1]) > e[0][0].hypot(e[0][1]) {
        e.swap(0, 1);
    }
    e
}

/// The map with the evaluations counted.
struct Eval<'a> {
    map: &'a SectionMap,
    evaluations: usize,
}

impl Eval<'_> {
    fn n(&mut self, x: Vector2<f64>) -> Option<Vector2<f64>> {
        self.evaluations += 1;
        self.map
            .next([x[0], x[1]])
            .ok()
            .map(|(y, _)| Vector2::new(y[0], y[1]))
    }

    fn jacobian(&mut self, x: Vector2<f64>, h: f64) -> Option<Matrix2<f64>> {
        let mut j = Matrix2::zeros();
        for col in 0..2 {
            let mut e = Vector2::zeros();
            e[col] = h;
            let (p, m) = (self.n(x + e)?, self.n(x - e)?);
            j.set_column(col, &((p - m) / (2.0 * h)));
        }
        Some(j)
    }
}

/// The Jacobian of `map` at `x` (central differences of step `h`).
pub fn jacobian(map: &SectionMap, x: [f64; 2], h: f64) -> Option<[[f64; 2]; 2]> {
    let mut ev = Eval {
        map,
        evaluations: 0,
    };
    let j = ev.jacobian(Vector2::new(x[0], x[1]), h)?;
    Some([[j[(0, 0)], j[(0, 1)]], [j[(1, 0)], j[(1, 1)]]])
}

/// Newton's method for a fixed point of `map` from `seed`.
pub fn newton(map: &SectionMap, seed: [f64; 2], opts: &SearchOptions) -> Option<[f64; 2]> {
    let mut ev = Eval {
        map,
        evaluations: 0,
    };
    let mut x = Vector2::new(seed[0], seed[1]);
    let mut f = ev.n(x)? - x;
    for _ in 0..opts.max_iterations {
        if f.amax() <= opts.tolerance {
            return Some([x[0], x[1]]);
        }
        let j = ev.jacobian(x, opts.step)? - Matrix2::identity();
        let d = j.lu().solve(&(-f))?;
        // Backtracking: the step that lowers the residual.
        let mut t = 1.0;
        let mut done = false;
        for _ in 0..8 {
            let xn = x + t * d;
            if let Some(nx) = ev.n(xn) {
                let fn_ = nx - xn;
                if fn_.amax() < f.amax() || fn_.amax() <= opts.tolerance {
                    x = xn;
                    f = fn_;
                    done = true;
                    break;
                }
            }
            t *= 0.5;
        }
        if !done {
            return None;
        }
    }
    (f.amax() <= opts.tolerance * 100.0).then_some([x[0], x[1]])
}

/// The fixed point of `biped` at the VLO state `x` (a fixed point of the VLO map at `energy`)
/// described on its section, with its stability.
pub fn describe(
    biped: &Biped,
    energy: f64,
    x: [f64; 2],
    opts: &SearchOptions,
) -> Option<BipedFixedPoint> {
    let b = precise(biped);
    let vlo_map = SectionMap {
        biped: b,
        section: Section::Vlo,
        energy,
    };
    let (next, step) = vlo_map.next(x).ok()?;
    let residual = (next[0] - x[0]).abs().max((next[1] - x[1]).abs());
    let running = step.gait == Gait::Running;
    let (section, state, map) = match (running, step.apex) {
        (true, Some(apex)) => {
            let m = SectionMap {
                biped: b,
                section: Section::Apex,
                energy,
            };
            (Section::Apex, [apex.height, apex.vx], m)
        }
        _ => (Section::Vlo, x, vlo_map),
    };
    let j = jacobian(&map, state, opts.step)?;
    let jm = Matrix2::new(j[0][0], j[0][1], j[1][0], j[1][1]);
    let eig = eigenvalues(&jm);
    let neutral = (section == Section::Apex)
        .then(|| {
            (0..2)
                .filter(|&i| eig[i][1] == 0.0 && (eig[i][0] - 1.0).abs() <= opts.neutral_tolerance)
                .min_by(|&a, &c| (eig[a][0] - 1.0).abs().total_cmp(&(eig[c][0] - 1.0).abs()))
        })
        .flatten();
    let radius = (0..2)
        .filter(|&i| Some(i) != neutral)
        .map(|i| eig[i][0].hypot(eig[i][1]))
        .fold(0.0, f64::max);
    let (height, vy, vx) = match section {
        Section::Vlo => (x[0], x[1], step.end.vx),
        Section::Apex => (state[0], 0.0, state[1]),
    };
    Some(BipedFixedPoint {
        section,
        height,
        vertical_speed: vy,
        forward_speed: vx,
        vlo: x,
        jacobian: j,
        eigenvalues: eig,
        neutral,
        spectral_radius: radius,
        stable: radius < 1.0,
        gait: step.gait,
        step_length: step.step_length.unwrap_or(step.distance),
        step_time: step.t1 - step.t0,
        mean_speed: step.mean_speed(),
        single_support: step.single_support,
        double_support: step.double_support,
        flight: step.flight,
        peak_force: step.peak_force[0].max(step.peak_force[1]),
        residual,
    })
}

/// The periodic gaits of `biped` at `energy`, ordered by VLO height.
pub fn fixed_points(biped: &Biped, energy: f64, opts: &SearchOptions) -> Vec<BipedFixedPoint> {
    let b = for_maps(biped);
    let map = SectionMap {
        biped: b,
        section: Section::Vlo,
        energy,
    };
    let n = opts.scan.max(2);
    let hi = 1.0f64.min(energy);
    let lo = opts.lowest.min(hi);
    let scan: Vec<(f64, Option<[f64; 2]>)> = (0..n)
        .map(|i| {
            let y = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
            (y, map.next([y, 0.0]).ok().map(|(x, _)| [x[0] - y, x[1]]))
        })
        .collect();
    let mut seeds = Vec::new();
    for w in scan.windows(2) {
        if let ((ya, Some(fa)), (yb, Some(fb))) = (w[0], w[1]) {
            for c in 0..2 {
                if (fa[c] < 0.0) != (fb[c] < 0.0) {
                    let t = fa[c] / (fa[c] - fb[c]);
                    seeds.push([ya + t * (yb - ya), 0.0]);
                }
            }
        }
    }
    let mut out: Vec<BipedFixedPoint> = Vec::new();
    let mut k = 0;
    while k < seeds.len() {
        let s = seeds[k];
        k += 1;
        let Some(x) = newton(&map, s, opts) else {
            continue;
        };
        if out
            .iter()
            .any(|p| (p.vlo[0] - x[0]).abs() < 1e-7 && (p.vlo[1] - x[1]).abs() < 1e-7)
        {
            continue;
        }
        // An asymmetric gait (a vertical speed at its VLO) seeds its mirror image too.
        if x[1].abs() > 1e-6 {
            seeds.push([x[0], -x[1]]);
        }
        if let Some(p) = describe(biped, energy, x, opts) {
            out.push(p);
        }
    }
    out.sort_by(|a, b| a.vlo[0].total_cmp(&b.vlo[0]));
    out
}

/// What a chart's cell holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChartCell {
    /// Periodic gaits found.
    pub fixed_points: usize,
    /// A stable one among them.
    pub stable: bool,
    /// The gait of the stable one (the least unstable one when none is stable).
    pub gait: Option<Gait>,
    /// Its spectral radius.
    pub spectral_radius: Option<f64>,
    /// Its mean speed.
    pub mean_speed: Option<f64>,
    /// Its step length.
    pub step_length: Option<f64>,
}

impl ChartCell {
    /// The cell of a model with these fixed points.
    pub fn of(points: &[BipedFixedPoint]) -> ChartCell {
        let best = points
            .iter()
            .min_by(|a, b| a.spectral_radius.total_cmp(&b.spectral_radius));
        ChartCell {
            fixed_points: points.len(),
            stable: best.is_some_and(|p| p.stable),
            gait: best.map(|p| p.gait),
            spectral_radius: best.map(|p| p.spectral_radius),
            mean_speed: best.map(|p| p.mean_speed),
            step_length: best.map(|p| p.step_length),
        }
    }
}

/// The cells of models `(biped, energy)`, in parallel, in their order.
pub fn chart(
    cells: &[(Biped, f64)],
    opts: &SearchOptions,
    progress: &dyn Progress,
) -> Vec<ChartCell> {
    crate::apex::sweep::par_map(
        cells,
        |(b, e)| ChartCell::of(&fixed_points(b, *e, opts)),
        progress,
    )
}

/// The parameter of a family of bipedal models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FamilyParam {
    /// Dimensionless stiffness `K`.
    Stiffness,
    /// Angle of attack from the vertical, rad.
    Alpha,
    /// Dimensionless energy.
    Energy,
}

/// The VLO map of a family of bipedal models in one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Family {
    /// The model at the start.
    pub base: Biped,
    /// The energy at the start.
    pub energy: f64,
    /// What varies.
    pub param: FamilyParam,
}

impl Family {
    /// The model and energy at `p`.
    pub fn at(&self, p: f64) -> Option<(Biped, f64)> {
        let mut b = for_maps(&self.base);
        let mut e = self.energy;
        match self.param {
            FamilyParam::Stiffness if p > 0.0 && p.is_finite() => b.k = p,
            FamilyParam::Alpha if p > 0.0 && p < std::f64::consts::FRAC_PI_2 => b.alpha = p,
            FamilyParam::Energy if p > 0.0 && p.is_finite() => e = p,
            _ => return None,
        }
        Some((b, e))
    }

    /// The value of the parameter of the base model.
    pub fn base_value(&self) -> f64 {
        match self.param {
            FamilyParam::Stiffness => self.base.k,
            FamilyParam::Alpha => self.base.alpha,
            FamilyParam::Energy => self.energy,
        }
    }
}

impl Map2 for Family {
    fn eval(&self, x: [f64; 2], p: f64) -> Option<[f64; 2]> {
        let (biped, energy) = self.at(p)?;
        SectionMap {
            biped,
            section: Section::Vlo,
            energy,
        }
        .next(x)
        .ok()
        .map(|(y, _)| y)
    }
}

/// The outcome of a start on the VLO section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum BasinOutcome {
    /// Within the tolerance of the fixed point.
    Converged {
        /// Steps taken to get there.
        steps: usize,
    },
    /// Survived every step without converging.
    Survived,
    /// Failed at the 1-based step.
    Failed {
        /// The step.
        step: usize,
        /// Why.
        failure: Failure,
    },
}

/// Where the starts `(height, vertical speed)` of the VLO section at `energy` go: to within
/// `tolerance` of `target` (max norm) within `steps` steps, survive, or fail.
pub fn basin(
    biped: &Biped,
    energy: f64,
    starts: &[[f64; 2]],
    target: Option<[f64; 2]>,
    steps: usize,
    tolerance: f64,
    progress: &dyn Progress,
) -> Vec<BasinOutcome> {
    let map = SectionMap {
        biped: biped.with_settings(BipedSettings {
            exact_peaks: false,
            ..biped.settings
        }),
        section: Section::Vlo,
        energy,
    };
    crate::apex::sweep::par_map(
        starts,
        |&x0| {
            let mut x = x0;
            for i in 1..=steps {
                match map.next(x) {
                    Ok((y, _)) => x = y,
                    Err(failure) => return BasinOutcome::Failed { step: i, failure },
                }
                if let Some(t) = target {
                    if (x[0] - t[0]).abs().max((x[1] - t[1]).abs()) <= tolerance {
                        return BasinOutcome::Converged { steps: i };
                    }
                }
            }
            BasinOutcome::Survived
        },
        progress,
    )
}

/// The step of `biped` from the VLO state `x` at `energy`.
pub fn vlo_step(biped: &Biped, energy: f64, x: [f64; 2]) -> Result<BipedStep, Failure> {
    SectionMap {
        biped: *biped,
        section: Section::Vlo,
        energy,
    }
    .next(x)
    .map(|(_, s)| s)
}
