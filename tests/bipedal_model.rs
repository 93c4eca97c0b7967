//! The bipedal spring-mass model (Geyer, Seyfarth & Blickhan 2006) checked against what is
//! independent of its code: the energy of every trajectory sample computed here from the state
//! and the feet, the one-leg model for a running gait that never has two legs on the ground, an
//! independent fixed-step RK4 of the three phases with its own event location, VLO map, Newton
//! and eigenvalues, the symmetry of the double-humped ground force of the walking gait, and a
//! scan of the eigenvalue moduli against the continuation's Neimark-Sacker event.
//!
//! The setting is the paper's: 80 kg, l0 = 1 m, g = 9.81 m/s^2, energy 820 J, stiffness in
//! kN/m and the angle of attack alpha0 from the horizontal. (The bipedal model is not re-exported
//! by the `hopsim` facade: it is reached through the crates, the root package's dependencies.)

use hopsim::apex::continuation::EventKind;
use hopsim::apex::continuation2d::{continue_fixed_point, Options2};
use hopsim::integrate::Tolerances;
use hopsim::model::{Apex, Leg};
use hopsim::sim::{simulate, RunOptions, RunOutcome};
use hopsim::stance::NumericalStance;
use hopsim_analysis::bipedal::{
    describe, fixed_points, newton, BipedFixedPoint, Family, FamilyParam, SearchOptions,
};
use hopsim_core::bipedal::{
    Biped, BipedPhase, BipedSettings, Config, Gait, RunEnd, Section, SectionMap,
};
use hopsim_core::stance::LegLaw;

const MASS: f64 = 80.0;
const G: f64 = 9.81;

/// Dimensionless stiffness of `k_kn` kN/m.
fn stiffness(k_kn: f64) -> f64 {
    1e3 * k_kn / (MASS * G)
}

/// The angle from the vertical of `alpha0_deg` from the horizontal.
fn alpha(alpha0_deg: f64) -> f64 {
    (90.0 - alpha0_deg).to_radians()
}

/// The dimensionless energy of 820 J.
fn energy() -> f64 {
    820.0 / (MASS * G)
}

fn tight() -> Tolerances {
    Tolerances {
        rtol: 1e-12,
        atol: 1e-12,
    }
}

/// The model at `k_kn` kN/m and `alpha0_deg`, linear legs, default settings.
fn walker(k_kn: f64, alpha0_deg: f64) -> Biped {
    Biped::new(LegLaw::default(), stiffness(k_kn), alpha(alpha0_deg)).unwrap()
}

/// The same model integrated at tolerance 1e-12.
fn precise(b: Biped) -> Biped {
    b.with_settings(BipedSettings {
        tolerances: tight(),
        ..BipedSettings::default()
    })
}

/// The walking fixed point of `b` at 820 J nearest the VLO height `near`.
fn walking_point(b: &Biped, near: f64) -> BipedFixedPoint {
    let points = fixed_points(b, energy(), &SearchOptions::default());
    *points
        .iter()
        .filter(|p| p.gait == Gait::Walking)
        .min_by(|a, c| (a.height - near).abs().total_cmp(&(c.height - near).abs()))
        .unwrap_or_else(|| panic!("no walking gait: {points:?}"))
}

/// The energy of a state with the feet on the ground, computed here: height, kinetic energy
/// and `K (1 - L)^2 / 2` of each compressed leg.
fn energy_of(k: f64, s: &[f64; 4], feet: &[Option<f64>; 2]) -> f64 {
    let mut e = s[1] + 0.5 * (s[2] * s[2] + s[3] * s[3]);
    for f in feet.iter().flatten() {
        let l = (s[0] - f).hypot(s[1]);
        if l < 1.0 {
            e += 0.5 * k * (1.0 - l) * (1.0 - l);
        }
    }
    e
}

/// 50 steps of the stable walking gait (k = 14 kN/m, alpha0 = 70 deg, 820 J) with the linear
/// legs at the default tolerances (1e-10) keep the energy to 1e-9 relative: every step's own
/// drift, every VLO's energy against the start's, and the energy of every trajectory sample
/// (every 0.01, computed here from the state and the feet on the ground). Both legs are
/// conservative, so the only loss is the integration's: RKN12(10) at 1e-10 per step keeps each
/// step's error far below 1e-10 and their sum over 50 steps below 1e-9 (measured: 5e-14 per
/// step, 2.3e-12 over the run, the same in the 6569 samples). The samples' leg forces are
/// checked too, against `K (1 - L)` (to 1e-12 body weights: the same state, one formula).
#[test]
fn a_walking_run_of_fifty_steps_conserves_energy_to_1e_9() {
    let b = walker(14.0, 70.0);
    let e = energy();
    let fp = walking_point(&b, 0.979);
    let vx = b.vlo_speed(e, fp.vlo[0], fp.vlo[1]).unwrap();
    let start = Config::at_vlo(fp.vlo[0], vx, fp.vlo[1]);
    assert!((energy_of(b.k, &start.s, &start.feet) - e).abs() < 1e-14);
    let run = b.run(start, 50, Some(0.01), 1_000_000);
    assert_eq!(run.end, RunEnd::Completed);
    assert_eq!(run.steps.len(), 50);
    let mut worst_step = 0.0f64;
    let mut worst_vlo = 0.0f64;
    for s in &run.steps {
        assert_eq!(s.gait, Gait::Walking, "step {}", s.step);
        assert!(s.double_support > 0.0 && s.flight == 0.0, "{s:?}");
        worst_step = worst_step.max(s.energy_drift);
        let v = s.end;
        let ev =
            v.height + 0.5 * (v.vx * v.vx + v.vy * v.vy) + 0.5 * b.k * (1.0 - v.height).powi(2);
        worst_vlo = worst_vlo.max(((ev - e) / e).abs());
    }
    let trace = run.trace.as_ref().unwrap();
    assert_eq!(trace.dropped, 0);
    let t_end = run.steps.last().unwrap().t1;
    assert!(trace.samples.len() as f64 >= t_end / 0.01);
    let mut worst_sample = 0.0f64;
    let mut worst_force = 0.0f64;
    let mut phases = [0usize; 3];
    for smp in &trace.samples {
        worst_sample = worst_sample.max(((energy_of(b.k, &smp.s, &smp.feet) - e) / e).abs());
        phases[match smp.phase {
            BipedPhase::Flight => 0,
            BipedPhase::Single => 1,
            BipedPhase::Double => 2,
        }] += 1;
        for i in 0..2 {
            let expected = smp.feet[i].map_or(0.0, |f| {
                let l = (smp.s[0] - f).hypot(smp.s[1]);
                (b.k * (1.0 - l)).max(0.0)
            });
            worst_force = worst_force.max((smp.force[i] - expected).abs());
        }
    }
    println!(
        "energy: worst step drift {worst_step:.2e}, worst VLO {worst_vlo:.2e}, worst of {} samples \
         {worst_sample:.2e} (phases flight/single/double {phases:?}); forces {worst_force:.1e}; \
         run max drift {:.2e}",
        trace.samples.len(),
        run.max_energy_drift
    );
    assert!(
        phases[0] == 0 && phases[1] > 0 && phases[2] > 0,
        "{phases:?}"
    );
    assert!(
        worst_step <= 1e-9 && run.max_energy_drift <= 1e-9,
        "{worst_step:e}"
    );
    assert!(worst_vlo <= 1e-9, "{worst_vlo:e}");
    assert!(worst_sample <= 1e-9, "{worst_sample:e}");
    assert!(worst_force <= 1e-12, "{worst_force:e}");
}

/// A running gait that never has two legs on the ground is the one-leg model: Seyfarth's
/// runner (k = 20 kN/m, alpha0 = 68 deg, apex 1 m at 5 m/s), both models at tolerance 1e-12,
/// gives the same apexes (height and speed) to 1e-10 for 10 steps. The two integrate the same
/// equations (one leg's spring and gravity) with the same method from the same touchdown, each
/// step's error about 1e-12; the stance map of this gait contracts (its apexes converge), so
/// the difference does not grow (measured: 7e-16 in height, 2e-15 in speed: the same steps).
/// No step of the bipedal run may have double support, and each must be running with one
/// touchdown. (Before the fixes of `bipedal/walk.rs` and `bipedal/phases.rs` that came with
/// this test, the swing leg landed at once beside the leg that had just landed from a flight,
/// and later the stance leg's take-off just after the body rose above the landing height was
/// missed: the run failed in its first step, then in its fifth.)
#[test]
fn a_running_gait_without_double_support_is_the_one_leg_model() {
    let (k, a) = (stiffness(20.0), alpha(68.0));
    let speed = 5.0 / G.sqrt();
    let steps = 10;
    let stance = NumericalStance {
        tolerances: tight(),
        ..NumericalStance::default()
    };
    let one = simulate(
        &stance,
        Leg { k, alpha: a },
        Apex { height: 1.0, speed },
        &RunOptions {
            steps,
            sample_interval: None,
            start_time: 0.0,
        },
    );
    assert_eq!(one.outcome, RunOutcome::Completed);
    let biped = precise(Biped::new(LegLaw::default(), k, a).unwrap());
    // Step 1 runs from the start apex to the first VLO; each later step (VLO to VLO) holds
    // the apex of the flight after the previous stance.
    let run = biped.run(Config::at_apex(1.0, speed), steps + 1, None, 0);
    assert_eq!(run.end, RunEnd::Completed, "{:?}", run.steps.last());
    assert_eq!(run.steps.len(), steps + 1);
    for s in &run.steps {
        assert_eq!(
            s.double_support, 0.0,
            "step {} had double support: {s:?}",
            s.step
        );
        assert_eq!(s.gait, Gait::Running, "step {}", s.step);
        assert_eq!(s.touchdowns, 1, "step {}", s.step);
        assert!(s.flight > 0.0);
    }
    assert!(run.steps[0].apex.is_none());
    let mut worst = [0.0f64; 2];
    for (i, rec) in one.steps.iter().enumerate() {
        let apex = run.steps[i + 1]
            .apex
            .unwrap_or_else(|| panic!("step {} has no apex", i + 2));
        worst[0] = worst[0].max((apex.height - rec.apex_height).abs());
        worst[1] = worst[1].max((apex.vx - rec.apex_speed).abs());
        assert!(
            (apex.height - rec.apex_height).abs() <= 1e-10
                && (apex.vx - rec.apex_speed).abs() <= 1e-10,
            "apex {}: bipedal ({}, {}), one leg ({}, {})",
            i + 1,
            apex.height,
            apex.vx,
            rec.apex_height,
            rec.apex_speed
        );
    }
    println!(
        "running: {} apexes, worst height {:.1e}, speed {:.1e}; last one-leg apex ({:.10}, {:.10})",
        one.steps.len(),
        worst[0],
        worst[1],
        one.steps.last().unwrap().apex_height,
        one.steps.last().unwrap().apex_speed
    );
}

/// An independent implementation of the bipedal model's VLO-to-VLO map: fixed-step classical
/// RK4 of the phases (single support: one leg's spring and gravity; double support: both legs;
/// flight: closed form), each event (the swing leg's touchdown when the body falls to
/// `cos(alpha)`, a leg's take-off at `L = 1`, the VLO `x = foot`, the arming of the swing
/// leg when the body rises above the landing height, and the forward speed's reversal, a
/// failure) tracked by the sign of its own function and located by bisection on the RK4 step
/// of a fraction of `h` from the start of the step that crosses it. After a flight the swing
/// leg waits for the body to rise above the landing height, as in the model.
struct Rk4Biped {
    k: f64,
    alpha: f64,
    h: f64,
}

/// The events of the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ev {
    Touchdown,
    Arm,
    TakeOff(usize),
    Vlo(usize),
    /// The forward speed reverses (the step fails).
    Backwards,
}

impl Rk4Biped {
    fn rhs(&self, s: &[f64; 4], feet: &[Option<f64>; 2]) -> [f64; 4] {
        let (mut ax, mut ay) = (0.0, -1.0);
        for f in feet.iter().flatten() {
            let (dx, dy) = (s[0] - f, s[1]);
            let l = (dx * dx + dy * dy).sqrt();
            if l < 1.0 {
                let p = self.k * (1.0 - l) / l;
                ax += p * dx;
                ay += p * dy;
            }
        }
        [s[2], s[3], ax, ay]
    }

    fn rk4(&self, s: &[f64; 4], feet: &[Option<f64>; 2], h: f64) -> [f64; 4] {
        let add = |a: &[f64; 4], b: &[f64; 4], c: f64| {
            [
                a[0] + c * b[0],
                a[1] + c * b[1],
                a[2] + c * b[2],
                a[3] + c * b[3],
            ]
        };
        let k1 = self.rhs(s, feet);
        let k2 = self.rhs(&add(s, &k1, 0.5 * h), feet);
        let k3 = self.rhs(&add(s, &k2, 0.5 * h), feet);
        let k4 = self.rhs(&add(s, &k3, h), feet);
        let mut out = *s;
        for i in 0..4 {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }

    fn value(&self, ev: Ev, s: &[f64; 4], feet: &[Option<f64>; 2]) -> f64 {
        let land = self.alpha.cos();
        match ev {
            Ev::Touchdown => land - s[1],
            Ev::Arm => s[1] - land,
            Ev::TakeOff(i) => {
                let f = feet[i].expect("a foot");
                (s[0] - f).hypot(s[1]) - 1.0
            }
            Ev::Vlo(i) => s[0] - feet[i].expect("a foot"),
            Ev::Backwards => -s[2],
        }
    }

    /// Integrates with the feet `feet` from `s` until the first of `events` rises through
    /// zero: the time taken, the state there and the event.
    fn support(&self, s0: [f64; 4], feet: [Option<f64>; 2], events: &[Ev]) -> (f64, [f64; 4], Ev) {
        let mut s = s0;
        let mut t = 0.0;
        let mut g: Vec<f64> = events.iter().map(|&e| self.value(e, &s, &feet)).collect();
        for _ in 0..(20.0 / self.h) as usize {
            let s1 = self.rk4(&s, &feet, self.h);
            let g1: Vec<f64> = events.iter().map(|&e| self.value(e, &s1, &feet)).collect();
            let mut first: Option<(f64, Ev)> = None;
            for (i, &ev) in events.iter().enumerate() {
                if g[i] < 0.0 && g1[i] >= 0.0 {
                    // Bisection on the fraction of the step.
                    let (mut lo, mut hi) = (0.0f64, 1.0f64);
                    for _ in 0..64 {
                        let mid = 0.5 * (lo + hi);
                        if self.value(ev, &self.rk4(&s, &feet, mid * self.h), &feet) < 0.0 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    if first.is_none_or(|(th, _)| hi < th) {
                        first = Some((hi, ev));
                    }
                }
            }
            if let Some((th, ev)) = first {
                return (t + th * self.h, self.rk4(&s, &feet, th * self.h), ev);
            }
            s = s1;
            g = g1;
            t += self.h;
        }
        panic!("no event from {s0:?} with the feet {feet:?}");
    }

    /// The VLO map at the energy `e`: from the VLO `(height, vertical speed)` on leg 0 (its
    /// foot at 0, leg 1 swinging) to the next VLO, with the step's time and its time in
    /// double support and in flight.
    fn vlo_map(&self, e: f64, x: [f64; 2]) -> Option<([f64; 2], [f64; 3])> {
        let (y, vy) = (x[0], x[1]);
        let v2 = 2.0 * (e - y - 0.5 * self.k * (1.0 - y) * (1.0 - y)) - vy * vy;
        if !(v2 > 0.0 && y < 1.0) {
            return None;
        }
        let land = self.alpha.cos();
        let mut s = [0.0, y, v2.sqrt(), vy];
        let mut feet = [Some(0.0), None];
        let mut next = 1;
        let mut armed = y > land;
        // The VLO is ahead only in a single support that starts behind its foot.
        let mut vlo_ahead = false;
        let (mut t, mut double, mut flight) = (0.0, 0.0, 0.0);
        for _ in 0..16 {
            let on: Vec<usize> = (0..2).filter(|&i| feet[i].is_some()).collect();
            match on.len() {
                0 => {
                    // Flight to the landing height, moving down.
                    let d = s[3] * s[3] + 2.0 * (s[1] - land);
                    if d < 0.0 {
                        return None;
                    }
                    let dt = s[3] + d.sqrt();
                    s = [s[0] + s[2] * dt, land, s[2], s[3] - dt];
                    feet[next] = Some(s[0] + self.alpha.sin());
                    next = 1 - next;
                    armed = false;
                    vlo_ahead = true;
                    t += dt;
                    flight += dt;
                }
                1 => {
                    let i = on[0];
                    let mut events = vec![
                        if armed { Ev::Touchdown } else { Ev::Arm },
                        Ev::TakeOff(i),
                        Ev::Backwards,
                    ];
                    if vlo_ahead {
                        events.push(Ev::Vlo(i));
                    }
                    let (dt, s1, ev) = self.support(s, feet, &events);
                    s = s1;
                    t += dt;
                    match ev {
                        Ev::Touchdown => {
                            feet[next] = Some(s[0] + self.alpha.sin());
                            next = 1 - next;
                        }
                        Ev::Arm => armed = true,
                        Ev::TakeOff(j) => feet[j] = None,
                        Ev::Vlo(_) => return Some(([s[1], s[3]], [t, double, flight])),
                        Ev::Backwards => return None,
                    }
                }
                _ => {
                    let events = [Ev::TakeOff(0), Ev::TakeOff(1), Ev::Backwards];
                    let (dt, s1, ev) = self.support(s, feet, &events);
                    s = s1;
                    t += dt;
                    double += dt;
                    let Ev::TakeOff(j) = ev else {
                        return None;
                    };
                    feet[j] = None;
                    armed = s[1] > land;
                    vlo_ahead = s[0] < feet[1 - j].unwrap();
                }
            }
        }
        None
    }

    fn map(&self, e: f64, x: [f64; 2]) -> [f64; 2] {
        self.vlo_map(e, x).expect("a step").0
    }

    /// The Jacobian of the map by central differences of step `d`.
    fn jacobian(&self, e: f64, x: [f64; 2], d: f64) -> [[f64; 2]; 2] {
        let mut j = [[0.0; 2]; 2];
        for c in 0..2 {
            let (mut p, mut m) = (x, x);
            p[c] += d;
            m[c] -= d;
            let (np, nm) = (self.map(e, p), self.map(e, m));
            for r in 0..2 {
                j[r][c] = (np[r] - nm[r]) / (2.0 * d);
            }
        }
        j
    }

    /// Newton's method on `N(x) - x = 0` from `x`, the Jacobian by central differences.
    fn fixed_point(&self, e: f64, mut x: [f64; 2]) -> ([f64; 2], f64) {
        for _ in 0..30 {
            let n = self.map(e, x);
            let f = [n[0] - x[0], n[1] - x[1]];
            let res = f[0].abs().max(f[1].abs());
            if res < 1e-14 {
                return (x, res);
            }
            let j = self.jacobian(e, x, 1e-6);
            let a = [[j[0][0] - 1.0, j[0][1]], [j[1][0], j[1][1] - 1.0]];
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            // (J - I) dx = -f.
            x[0] += (-f[0] * a[1][1] + f[1] * a[0][1]) / det;
            x[1] += (-f[1] * a[0][0] + f[0] * a[1][0]) / det;
        }
        let n = self.map(e, x);
        (x, (n[0] - x[0]).abs().max((n[1] - x[1]).abs()))
    }
}

/// The eigenvalues of a 2 x 2 matrix as `[re, im]`, the one with `im >= 0` first.
fn eigenvalues(j: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let tr = j[0][0] + j[1][1];
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc < 0.0 {
        let im = (-disc).sqrt();
        [[0.5 * tr, im], [0.5 * tr, -im]]
    } else {
        let r = disc.sqrt();
        [[0.5 * tr + r, 0.0], [0.5 * tr - r, 0.0]]
    }
}

/// The walking fixed point at k = 14 kN/m, alpha0 = 70 deg, 820 J and its eigenvalues agree
/// with an independent implementation written here ([`Rk4Biped`]: fixed-step RK4, its own
/// event location, VLO map, Newton and eigenvalues): the state to 1e-8 and the eigenvalues
/// to 1e-5. RK4 at `h = 5e-5` has a global error of order `h^4` (about 1e-17 times the
/// solution's fourth derivative, large in double support with two springs of K = 17.8): the
/// test checks that halving `h` changes the map by less than 1e-11 at the fixed point, so the
/// reference is converged far below the tolerances. The model's own map is integrated at
/// 1e-12 and its Newton stops at a residual of 1e-11; amplified by `(I - J)^-1` (the
/// Jacobian's entries reach 4.8) that gives the fixed point to about 1e-10. The eigenvalues
/// come from central differences of step 1e-5 (library) and 1e-6 (here) of maps accurate to
/// about 1e-12 and 1e-14: errors about 1e-7 and 1e-8, well inside 1e-5. (Measured: halving
/// `h` changes the map by 3e-14; the fixed points differ by 8e-11, the library's vertical
/// speed 8.0e-11 against 2.6e-13 here, and the eigenvalues by 6.6e-8.)
#[test]
fn the_walking_fixed_point_matches_an_independent_rk4() {
    let (k, a) = (stiffness(14.0), alpha(70.0));
    let e = energy();
    let b = Biped::new(LegLaw::default(), k, a).unwrap();
    let lib = walking_point(&b, 0.979);
    let reference = Rk4Biped {
        k,
        alpha: a,
        h: 5e-5,
    };
    let (x, residual) = reference.fixed_point(e, [0.979, 0.0]);
    // Converged in the step: h/2 gives the same map.
    let finer = Rk4Biped {
        h: 2.5e-5,
        ..reference
    };
    let (n1, info) = reference.vlo_map(e, x).unwrap();
    let n2 = finer.map(e, x);
    let step_change = (n1[0] - n2[0]).abs().max((n1[1] - n2[1]).abs());
    let j = reference.jacobian(e, x, 1e-6);
    let ev = eigenvalues(&j);
    let mut lib_ev = lib.eigenvalues;
    if lib_ev[0][1] < lib_ev[1][1] {
        lib_ev.swap(0, 1);
    }
    let state_err = (x[0] - lib.vlo[0]).abs().max((x[1] - lib.vlo[1]).abs());
    let ev_err = (0..2)
        .map(|i| {
            (ev[i][0] - lib_ev[i][0])
                .abs()
                .max((ev[i][1] - lib_ev[i][1]).abs())
        })
        .fold(0.0, f64::max);
    println!(
        "rk4: fixed point ({:.12}, {:.3e}), residual {residual:.1e}, step change \
         {step_change:.1e}; library ({:.12}, {:.3e}); state error {state_err:.2e}; \
         eigenvalues {:.8} +- {:.8}i (library {:.8} +- {:.8}i), error {ev_err:.2e}; step \
         time {:.8} (library {:.8}), double support {:.8} (library {:.8})",
        x[0],
        x[1],
        lib.vlo[0],
        lib.vlo[1],
        ev[0][0],
        ev[0][1],
        lib_ev[0][0],
        lib_ev[0][1],
        info[0],
        lib.step_time,
        info[1],
        lib.double_support
    );
    assert!(residual < 1e-13, "{residual:e}");
    assert!(step_change < 1e-11, "{step_change:e}");
    assert_eq!(info[2], 0.0, "walking has no flight");
    assert!(info[1] > 0.1, "walking has double support");
    assert_eq!(lib.gait, Gait::Walking);
    assert!(lib.stable);
    assert!(state_err <= 1e-8, "{x:?} vs {:?}", lib.vlo);
    assert!(ev_err <= 1e-5, "{ev:?} vs {lib_ev:?}");
    // The known values: VLO height 0.97919, eigenvalues 0.8232 +- 0.2268i.
    assert!((x[0] - 0.97919).abs() < 1e-5 && x[1].abs() < 1e-8);
    assert!((ev[0][0] - 0.8232).abs() < 1e-4 && (ev[0][1] - 0.2268).abs() < 1e-4);
    // The step's times too (they follow from the same events).
    assert!((info[0] - lib.step_time).abs() < 1e-8 && (info[1] - lib.double_support).abs() < 1e-8);
}

/// The vertical ground force of the stable walking gait (k = 14 kN/m, alpha0 = 70 deg, 820 J)
/// under a leg over its stride, from its touchdown to its next touchdown, is double-humped:
/// during its contact two maxima above body weight with one minimum between them, below body
/// weight, at its VLO (where it is the whole ground force), and zero in its swing; and it is
/// symmetric about the VLO, as is the total vertical force of both legs (which peaks at
/// 2 body weights in the middle of double support): the forces at `t_vlo - s` and
/// `t_vlo + s` agree to 1e-7 body weights.
///
/// The run is sampled at `dt = T / 2000` (T the step time) from a VLO at t = 0, so that
/// `t_vlo +- s` about the next VLO (`T = 2000 dt`) are sample times. The gait is symmetric in
/// time about its VLO (vertical speed zero there), so the differences are the errors of the
/// fixed point (Newton's residual 1e-11, its vertical speed about 1e-10) carried over a step,
/// and of the integration and the dense samples at 1e-12: of order `K` (17.8) times 1e-10 in
/// the leg lengths, about 1e-9 (measured: 6e-10 under the leg, 1.1e-9 in the total); 1e-7
/// leaves margin for that estimate and still rejects any visible asymmetry (the humps stand
/// 0.73 body weights above the dip).
#[test]
fn the_walking_ground_force_is_double_humped_and_symmetric_about_the_vlo() {
    let b = precise(walker(14.0, 70.0));
    let e = energy();
    let fp = walking_point(&b, 0.979);
    let vx = b.vlo_speed(e, fp.vlo[0], fp.vlo[1]).unwrap();
    let start = Config::at_vlo(fp.vlo[0], vx, fp.vlo[1]);
    let first = b.run(start, 1, None, 0);
    let period = first.steps[0].t1;
    let n = 2000usize;
    let dt = period / n as f64;
    let run = b.run(start, 3, Some(dt), 100_000);
    assert_eq!(run.end, RunEnd::Completed);
    assert!((run.steps[0].t1 - period).abs() < 1e-15);
    let samples = &run.trace.as_ref().unwrap().samples;
    assert!(samples.len() > 3 * n);
    for (i, s) in samples.iter().enumerate().take(3 * n) {
        assert!((s.t - i as f64 * dt).abs() < 1e-12, "sample {i} at {}", s.t);
    }
    // Leg 1 lands in step 1 and is the stance leg at the VLO that ends it (sample n).
    let vlo = run.steps[0].end;
    assert_eq!(vlo.leg, 1);
    assert!((vlo.t - n as f64 * dt).abs() < 1e-12);
    let leg = 1;
    // The vertical force under the leg: its force along the leg, times y / L.
    let under = |i: usize| -> f64 {
        let s = &samples[i];
        s.feet[leg].map_or(0.0, |f| s.force[leg] * s.s[1] / (s.s[0] - f).hypot(s.s[1]))
    };
    let on = |i: usize| samples[i].feet[leg].is_some();
    let td = (0..samples.len()).find(|&i| on(i)).expect("a touchdown");
    let off = (td..samples.len()).find(|&i| !on(i)).expect("a take-off");
    let next_td = (off..samples.len())
        .find(|&i| on(i))
        .expect("the next touchdown");
    // The stride: two steps.
    assert!((next_td - td).abs_diff(2 * n) <= 1, "{td} {off} {next_td}");
    // In its swing the leg carries nothing.
    assert!(samples[off..next_td]
        .iter()
        .all(|s| s.feet[leg].is_none() && s.force[leg] == 0.0));
    let force: Vec<f64> = (td..off).map(under).collect();
    let maxima: Vec<usize> = (1..force.len() - 1)
        .filter(|&i| force[i] > force[i - 1] && force[i] >= force[i + 1])
        .collect();
    let minima: Vec<usize> = (1..force.len() - 1)
        .filter(|&i| force[i] < force[i - 1] && force[i] <= force[i + 1])
        .collect();
    assert_eq!(maxima.len(), 2, "maxima at {maxima:?}");
    assert_eq!(minima.len(), 1, "minima at {minima:?}");
    let (m0, m1, dip) = (maxima[0] + td, maxima[1] + td, minima[0] + td);
    assert!(m0 < dip && dip < m1);
    assert_eq!(dip, n, "the dip at sample {dip}, the VLO at {n}");
    assert!(under(m0) > 1.0 && under(m1) > 1.0 && under(dip) < 1.0);
    // At the VLO only the stance leg pulls, vertically: its force is the whole ground force.
    assert!((under(n) - vlo.force).abs() < 1e-9 && (samples[n].ground[1] - vlo.force).abs() < 1e-9);
    // The contact is centred on the VLO.
    assert!((off - n).abs_diff(n - td) <= 1, "{td} {n} {off}");
    let mut worst = [0.0f64; 2];
    for s in 1..n {
        worst[0] = worst[0].max((under(n - s) - under(n + s)).abs());
        let (before, after) = (samples[n - s].ground[1], samples[n + s].ground[1]);
        worst[1] = worst[1].max((before - after).abs());
    }
    let total_peak = samples[..2 * n]
        .iter()
        .map(|s| s.ground[1])
        .fold(0.0, f64::max);
    println!(
        "ground force: leg contact {} samples (dt {dt:.3e}), humps {:.6} and {:.6} at VLO -{:.6} \
         and +{:.6}, dip {:.6} at the VLO; symmetry error under the leg {:.2e}, total {:.2e} \
         (total peak {total_peak:.4}); fixed point vy {:.1e}",
        force.len(),
        under(m0),
        under(m1),
        (n - m0) as f64 * dt,
        (m1 - n) as f64 * dt,
        under(dip),
        worst[0],
        worst[1],
        fp.vlo[1]
    );
    assert!((under(m0) - under(m1)).abs() < 1e-7 && (n - m0).abs_diff(m1 - n) <= 1);
    assert!(worst[0] <= 1e-7 && worst[1] <= 1e-7, "{worst:?}");
}

/// The Neimark-Sacker event of the walking branch of alpha0 = 70 deg at 820 J, followed in the
/// stiffness from the stable gait at k = 14 kN/m by `continue_fixed_point` on [`Family`]
/// (k from 12 to 20 kN/m), lies where an independent scan of the spectral radius crosses 1:
/// `fixed_points` every 0.01 kN/m from 14 to 20 kN/m (the walking gait with complex
/// eigenvalues nearest the previous one), the one sign change of `radius - 1` refined by
/// bisection (Newton on the map from the neighbouring fixed point, `describe` for the
/// eigenvalues). The two agree to 1e-4 in K (dimensionless). Both locate the zero of the
/// same quantity (|lambda| - 1 of the complex pair; the continuation's test function is
/// `det J - 1 = |lambda|^2 - 1`) from Jacobians by central differences (steps 1e-5 and about
/// 2e-5) of maps integrated at 1e-12: |lambda| is known to a few 1e-8, and it grows by 0.035
/// per unit of K there, so each location is good to about 1e-6 in K (measured: 1.1e-6, the
/// event at k = 16.57633 kN/m; 1e-4 is the brief's tolerance).
#[test]
fn the_neimark_sacker_crossing_agrees_with_a_scan_of_the_eigenvalues() {
    let b = walker(14.0, 70.0);
    let e = energy();
    let fp = walking_point(&b, 0.979);
    assert!(fp.stable && fp.eigenvalues[0][1] != 0.0);
    let family = Family {
        base: b,
        energy: e,
        param: FamilyParam::Stiffness,
    };
    let branch = continue_fixed_point(
        &family,
        fp.vlo,
        b.k,
        (stiffness(12.0), stiffness(20.0)),
        &Options2::default(),
    )
    .unwrap();
    let ns: Vec<_> = branch
        .events
        .iter()
        .filter(|ev| ev.kind == EventKind::NeimarkSacker)
        .collect();
    assert_eq!(ns.len(), 1, "{:?}", branch.events);
    let event = ns[0].point;
    let [re, im] = event.eigenvalues[0];
    assert!(
        (re.hypot(im) - 1.0).abs() < 1e-5 && im.abs() > 0.1,
        "{event:?}"
    );
    // The scan, independent of the branch: from k = 14 to 20 kN/m every 0.01 kN/m, the
    // walking fixed point with complex eigenvalues nearest the previous one (from the start's),
    // its spectral radius - 1.
    let opts = SearchOptions::default();
    let excess = |k: f64, near: [f64; 2]| -> ([f64; 2], f64) {
        let m = Biped { k, ..b };
        let p = fixed_points(&m, e, &opts)
            .into_iter()
            .filter(|p| p.gait == Gait::Walking && p.eigenvalues[0][1] != 0.0)
            .min_by(|x, y| {
                (x.vlo[0] - near[0])
                    .abs()
                    .total_cmp(&(y.vlo[0] - near[0]).abs())
            })
            .unwrap_or_else(|| panic!("no walking gait at K = {k}"));
        (p.vlo, p.spectral_radius - 1.0)
    };
    let grid: Vec<f64> = (0..=600)
        .map(|i| stiffness(14.0 + 0.01 * i as f64))
        .collect();
    let mut near = fp.vlo;
    let values: Vec<([f64; 2], f64)> = grid
        .iter()
        .map(|&k| {
            let v = excess(k, near);
            near = v.0;
            v
        })
        .collect();
    let crossings: Vec<usize> = (0..grid.len() - 1)
        .filter(|&i| (values[i].1 < 0.0) != (values[i + 1].1 < 0.0))
        .collect();
    assert_eq!(crossings.len(), 1, "{values:?}");
    let i = crossings[0];
    let (mut lo, mut hi) = (grid[i], grid[i + 1]);
    let (mut x, mut g_lo) = values[i];
    let precise_map = |k: f64| SectionMap {
        biped: precise(Biped { k, ..b }),
        section: Section::Vlo,
        energy: e,
    };
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        x = newton(&precise_map(mid), x, &opts).expect("a fixed point");
        let p = describe(&Biped { k: mid, ..b }, e, x, &opts).expect("described");
        let g = p.spectral_radius - 1.0;
        if (g < 0.0) == (g_lo < 0.0) {
            lo = mid;
            g_lo = g;
        } else {
            hi = mid;
        }
    }
    let scanned = 0.5 * (lo + hi);
    let err = (scanned - event.param).abs();
    println!(
        "neimark-sacker: continuation K = {:.9} (k = {:.7} kN/m, |lambda| = {:.9}, {} \
         evaluations), scan K = {scanned:.9} (k = {:.7} kN/m); difference {err:.2e} in K",
        event.param,
        event.param * MASS * G / 1e3,
        re.hypot(im),
        branch.evaluations,
        scanned * MASS * G / 1e3
    );
    assert!(err <= 1e-4, "{err:e}");
    // The branch is stable from k = 14 kN/m to the event and not after it. (Below 13.6 kN/m
    // its eigenvalues are real, one of them passes +1 near 13.2 kN/m.)
    for p in branch.points.iter().filter(|p| p.param >= b.k) {
        if (p.param - event.param).abs() > 1e-3 {
            assert_eq!(p.stable, p.param < event.param, "{p:?}");
        }
    }
}

/// The library's VLO map against the RK4 reference ([`Rk4Biped`], h = 1e-4) over a grid of
/// models and starts at 820 J (k 7.5 to 30 kN/m, alpha0 62 to 74 deg, VLO heights 0.87 to
/// 0.99, vertical speeds 0 and 0.05) and of Seyfarth's runner (k = 20 kN/m, alpha0 = 68 deg)
/// at its energy (apex 1 m at 5 m/s), which holds walking, grounded running and running steps
/// and failures (falling backwards, stumbling): both define the step or neither does, and
/// where they do the next VLO agrees to 1e-9 (the library at 1e-12, the reference converged
/// to about 1e-13; measured: 5e-14). With it, the start that caught the trailing leg's
/// take-off missed in the first step of a short double support (k = 10 kN/m, alpha0 = 70
/// deg, VLO (0.872, 0): double support 0.0688, not 0.406 with the trailing leg pulling as a
/// stretched spring).
#[test]
fn the_vlo_map_matches_the_rk4_reference_over_gaits_and_failures() {
    let e = energy();
    let mut worst = 0.0f64;
    let mut gaits = [0usize; 3];
    let mut failures = 0;
    let mut cases: Vec<(f64, f64, f64, f64, f64)> = vec![(10.0, 70.0, e, 0.872, 0.0)];
    for kn in [7.5, 10.0, 15.0, 20.0, 25.0, 30.0] {
        for a0 in [62.0, 66.0, 70.0, 74.0] {
            for y in [0.87, 0.90, 0.93, 0.96, 0.99] {
                for vy in [0.0, 0.05] {
                    cases.push((kn, a0, e, y, vy));
                }
            }
        }
    }
    let runner = 1.0 + 0.5 * 25.0 / G;
    for y in [0.86, 0.88, 0.90, 0.92] {
        for vy in [-0.1, 0.0, 0.1] {
            cases.push((20.0, 68.0, runner, y, vy));
        }
    }
    for (kn, a0, e, y, vy) in cases {
        let b = precise(walker(kn, a0));
        let reference = Rk4Biped {
            k: b.k,
            alpha: b.alpha,
            h: 1e-4,
        };
        let map = SectionMap {
            biped: b,
            section: Section::Vlo,
            energy: e,
        };
        match (map.next([y, vy]), reference.vlo_map(e, [y, vy])) {
            (Ok((x, step)), Some((xr, info))) => {
                let d = (x[0] - xr[0]).abs().max((x[1] - xr[1]).abs());
                worst = worst.max(d);
                assert!(
                    d <= 1e-9 && (step.double_support - info[1]).abs() <= 1e-8,
                    "k = {kn}, alpha0 = {a0}, e = {e}, VLO ({y}, {vy}): {x:?} ({:?}, double \
                     support {}) against {xr:?} (double support {})",
                    step.gait,
                    step.double_support,
                    info[1]
                );
                gaits[match step.gait {
                    Gait::Walking => 0,
                    Gait::GroundedRunning => 1,
                    Gait::Running => 2,
                }] += 1;
            }
            (Err(_), None) => failures += 1,
            (lib, reference) => panic!(
                "k = {kn}, alpha0 = {a0}, e = {e}, VLO ({y}, {vy}): the library {lib:?}, the \
                 reference {reference:?}"
            ),
        }
    }
    println!(
        "maps: walking/grounded running/running {gaits:?}, both failed {failures}, worst \
         difference {worst:.1e}"
    );
    assert!(gaits.iter().all(|&n| n > 0) && failures > 0, "{gaits:?}");
}

/// A brief rise of the body above the landing height inside one integration step arms the
/// swing leg. From the VLO (0.896, -0.05) below the landing height (0.9511) at k = 12.5 kN/m,
/// alpha0 = 72 deg, 820 J the body rises 1.5e-3 above it for 0.12 (t = 0.647 to 0.769): the
/// swing leg is armed and lands, a double support of 0.042 follows and the step reaches the
/// next VLO at (0.90611, 0.22079) (the RK4 reference). The combined event function is the
/// largest of the armed events', and at the end of that step the largest is the stance leg's
/// take-off, so the rise is found by the phase's own check of each step where the height
/// peaks (the step taken again watching the rise alone); without it the leg took off at
/// t = 0.812 below the landing height and the step failed with `stumble`.
#[test]
fn a_brief_rise_above_the_landing_height_arms_the_swing_leg() {
    let b = precise(walker(12.5, 72.0));
    let e = energy();
    let reference = Rk4Biped {
        k: b.k,
        alpha: b.alpha,
        h: 1e-4,
    };
    let (xr, info) = reference.vlo_map(e, [0.896, -0.05]).unwrap();
    assert!((xr[0] - 0.90611).abs() < 1e-5 && info[1] > 0.04);
    let map = SectionMap {
        biped: b,
        section: Section::Vlo,
        energy: e,
    };
    let (x, step) = map.next([0.896, -0.05]).expect("a step to the VLO");
    assert!(
        (x[0] - xr[0]).abs().max((x[1] - xr[1]).abs()) < 1e-9,
        "{x:?} vs {xr:?}"
    );
    assert!((step.double_support - info[1]).abs() < 1e-8);
}
