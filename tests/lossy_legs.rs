//! The legs that lose and gain energy, checked against what is independent of their code: the
//! energy balance of every step, an independent fixed-step RK4 of vibly's daslip equations in
//! SI units (its own nominal stance, replay by linear interpolation and event search), the
//! limits of the damping (a stiff damper gives the plain spring, a soft one a spring force
//! equal to the actuator's), the nominal gait's return for every damping, and the damped leg
//! against the closed form of a vertical hop (a damped oscillator about the static
//! compression).

use hopsim::apex::ApexMap;
use hopsim::integrate::Tolerances;
use hopsim::model::{Apex, Failure, Leg, Touchdown};
use hopsim::stance::force::{DampedLeg, DaslipLeg, LegLaw, NominalGait};
use hopsim::stance::{LinearSpring, NumericalStance, StanceModel};

const G: f64 = 9.81;
/// vibly's first guinea-fowl fit.
const MASS: f64 = 1.3667;
const L0: f64 = 0.215689;
const ALPHA: f64 = 0.596013;
const APEX_HEIGHT_M: f64 = 0.19611;
const APEX_SPEED_M_S: f64 = 2.662274;

fn time_scale() -> f64 {
    (L0 / G).sqrt()
}

fn speed_scale() -> f64 {
    (G * L0).sqrt()
}

fn nominal_apex() -> Apex {
    Apex {
        height: APEX_HEIGHT_M / L0,
        speed: APEX_SPEED_M_S / speed_scale(),
    }
}

fn tight() -> Tolerances {
    Tolerances {
        rtol: 1e-12,
        atol: 1e-12,
    }
}

/// The symmetric (periodic) stiffness of the nominal gait, at tight tolerances.
fn nominal_k() -> f64 {
    let apex = nominal_apex();
    let td = Touchdown::new(
        apex.speed,
        (2.0 * (apex.height - ALPHA.cos())).sqrt(),
        ALPHA,
    );
    let stance = NumericalStance {
        tolerances: tight(),
        ..NumericalStance::default()
    };
    hopsim::bvp::solve(&td, &stance).unwrap().k_star
}

/// The numerical stance of the daslip leg with damping `d_s` seconds (the guinea fowl's
/// nominal gait at stiffness `k`).
fn daslip(k: f64, d_s: f64, tolerances: Tolerances) -> NumericalStance {
    let leg = DaslipLeg::new(
        0.1,
        d_s / time_scale(),
        NominalGait {
            k,
            alpha: ALPHA,
            apex: nominal_apex(),
        },
    )
    .unwrap();
    NumericalStance {
        tolerances,
        law: LegLaw::Daslip(leg),
        ..NumericalStance::default()
    }
}

fn leg_of(stance: &NumericalStance) -> DaslipLeg {
    match stance.law {
        LegLaw::Daslip(d) => d,
        _ => unreachable!(),
    }
}

/// Touchdowns off the nominal gait (apex height in leg lengths, speed in Froude numbers, angle).
fn off_nominal() -> Vec<Touchdown> {
    [
        (1.0, 1.6, 0.55),
        (0.95, 2.2, 0.62),
        (1.1, 1.2, 0.50),
        (0.92, 1.9, 0.66),
    ]
    .iter()
    .map(|&(h, v, a): &(f64, f64, f64)| Touchdown::new(v, (2.0 * (h - a.cos())).sqrt(), a))
    .collect()
}

#[test]
fn every_stance_balances_its_energy_to_1e9() {
    let k = nominal_k();
    let damped = [
        DampedLeg::new(0.3, 0.0).unwrap(),
        DampedLeg::new(1.0, 0.02).unwrap(),
        DampedLeg::new(2.0, 0.05).unwrap(),
    ];
    let mut legs: Vec<NumericalStance> = [0.001, 0.01, 0.1, 1.0]
        .iter()
        .map(|&d| daslip(k, d, Tolerances::default()))
        .collect();
    legs.extend(damped.iter().map(|&d| NumericalStance {
        law: LegLaw::Damped(d),
        ..NumericalStance::default()
    }));
    let mut checked = 0;
    for leg in &legs {
        for td in off_nominal() {
            let lo = match leg.stance(k, &td) {
                Ok(lo) => lo,
                Err(_) => continue,
            };
            let w = lo.work.expect("a lossy leg reports its work");
            let e0 = td.state().flight_energy();
            let change = lo.state.flight_energy() - e0;
            let residual = change - w.damper - w.actuator;
            assert!(
                (residual / e0).abs() < 1e-9,
                "{:?}: residual {residual} of {e0}",
                leg.law
            );
            assert!((lo.energy_drift - residual / e0).abs() < 1e-15);
            assert!(
                w.damper <= 0.0,
                "the damper only takes energy: {}",
                w.damper
            );
            // Not a balance of zeros: the legs do change the energy.
            assert!(change.abs() > 1e-4, "{:?}: change {change}", leg.law);
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
}

#[test]
fn the_nominal_apex_returns_to_itself_for_every_damping() {
    let k = nominal_k();
    let apex = nominal_apex();
    for d in [0.001, 0.005, 0.01, 0.05, 0.1, 0.19, 1.0, 10.0] {
        let map = ApexMap::new(
            daslip(k, d, tight()),
            Leg { k, alpha: ALPHA },
            apex.energy(),
        );
        let next = map.next_apex(&apex).unwrap();
        let (dy, dv) = (next.height - apex.height, next.speed - apex.speed);
        assert!(
            dy.abs() < 1e-10 && dv.abs() < 1e-10,
            "D = {d} s: {dy:e}, {dv:e}"
        );
    }
}

#[test]
fn a_stiff_damper_gives_the_plain_spring() {
    // With damping D the actuator moves at most T |F_s - F_a| / (D K); the spring force then
    // differs from the plain spring's by at most K times that, and the lift-off velocity by at
    // most T times that again (unit mass): |dv| <= T^2 (F_s + F_a)_max / D.
    let k = nominal_k();
    let plain = hopsim::stance::IntegratedStance::with_law(
        &NumericalStance {
            tolerances: tight(),
            ..NumericalStance::default()
        },
        LinearSpring,
    );
    let mut last = f64::INFINITY;
    for d_s in [1.0, 10.0, 100.0, 1000.0] {
        let stance = daslip(k, d_s, tight());
        let d = d_s / time_scale();
        for td in off_nominal() {
            let a = plain.stance(k, &td).unwrap();
            let b = stance.stance(k, &td).unwrap();
            let w = b.work.unwrap();
            let t = a.duration.max(b.duration);
            let bound = t * t * (w.peak_force + 0.6 * k) / d;
            let dv = (a.state.vx - b.state.vx)
                .abs()
                .max((a.state.vy - b.state.vy).abs());
            assert!(dv <= bound, "D = {d_s} s: {dv} > {bound}");
            if td == off_nominal()[0] {
                // The difference shrinks as 1 / D.
                assert!(
                    dv < last / 5.0 || dv < 1e-11,
                    "D = {d_s}: {dv} after {last}"
                );
                last = dv;
            }
        }
    }
}

#[test]
fn a_soft_damper_makes_the_spring_force_follow_the_actuator() {
    let k = nominal_k();
    let td = off_nominal()[0];
    let mut gaps = Vec::new();
    for d_s in [1e-3, 1e-4] {
        let stance = daslip(k, d_s, Tolerances::default());
        let leg = leg_of(&stance);
        let times = |t: f64| (1..50).map(|i| t * i as f64 / 50.0).collect::<Vec<_>>();
        let (lo, trace) = stance.stance_traced(k, &td, &times).unwrap();
        let t = times(lo.duration);
        // Past the first relaxation time the spring force is the actuator's.
        let gap = t
            .iter()
            .zip(&trace)
            .filter(|(t, _)| **t > 10.0 * d_s / time_scale())
            .map(|(t, (_, f))| (f - leg.actuator_force(*t)).abs())
            .fold(0.0, f64::max);
        gaps.push(gap);
    }
    // The gap falls with D (as D K la', la' bounded).
    assert!(gaps[1] < gaps[0] / 5.0, "{gaps:?}");
    assert!(gaps[1] < 0.02, "{gaps:?} body weights");
}

/// vibly's daslip equations in SI units, integrated by fixed-step RK4 with their own event
/// search (a re-taken RK4 step of the bisected length), with their own nominal stance and its
/// force replayed by linear interpolation as vibly's `np.interp` does.
mod rk4_daslip {
    use super::{ALPHA, G, L0, MASS};

    const DT: f64 = 2e-6;

    fn rk4<const N: usize>(f: &dyn Fn(&[f64; N]) -> [f64; N], y: &[f64; N], h: f64) -> [f64; N] {
        let add = |a: &[f64; N], b: &[f64; N], s: f64| {
            let mut o = *a;
            for i in 0..N {
                o[i] += s * b[i];
            }
            o
        };
        let k1 = f(y);
        let k2 = f(&add(y, &k1, h / 2.0));
        let k3 = f(&add(y, &k2, h / 2.0));
        let k4 = f(&add(y, &k3, h));
        let mut o = *y;
        for i in 0..N {
            o[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        o
    }

    /// Integrates `y' = f(y)` (time the last component) until `g` rises through zero; the
    /// state there (bisection on the length of the last step) and the values of `observe`.
    fn to_event<const N: usize>(
        f: &dyn Fn(&[f64; N]) -> [f64; N],
        g: &dyn Fn(&[f64; N]) -> f64,
        y0: [f64; N],
        mut observe: impl FnMut(&[f64; N]),
    ) -> [f64; N] {
        let mut y = y0;
        // Leave the start (where g may be zero) first.
        for _ in 0..1_000_000 {
            let y1 = rk4(f, &y, DT);
            if g(&y) < 0.0 && g(&y1) >= 0.0 {
                let (mut lo, mut hi) = (0.0, DT);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if g(&rk4(f, &y, mid)) < 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return rk4(f, &y, hi);
            }
            y = y1;
            observe(&y);
        }
        panic!("no event");
    }

    /// The nominal stance (plain spring, rest length `l0`, stiffness `k` N/m) from the apex
    /// `(h, v)`: the spring force at every step against the time since touchdown.
    pub fn nominal_force(k: f64, h: f64, v: f64) -> (Vec<f64>, Vec<f64>) {
        let f = |y: &[f64; 5]| {
            let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
            let q = k * (L0 - l) / (MASS * l);
            [y[2], y[3], q * y[0], q * y[1] - G, 1.0]
        };
        let g = |y: &[f64; 5]| (y[0] * y[0] + y[1] * y[1]).sqrt() - L0;
        let y0 = [
            -L0 * ALPHA.sin(),
            L0 * ALPHA.cos(),
            v,
            -(2.0 * G * (h - L0 * ALPHA.cos())).sqrt(),
            0.0,
        ];
        let (mut t, mut force) = (vec![0.0], vec![0.0]);
        let end = to_event(&f, &g, y0, |y| {
            let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
            t.push(y[4]);
            force.push(k * (L0 - l));
        });
        t.push(end[4]);
        force.push(0.0);
        (t, force)
    }

    /// `np.interp(t, ts, fs)` with zero outside.
    fn interp(ts: &[f64], fs: &[f64], t: f64) -> f64 {
        if t <= ts[0] || t >= ts[ts.len() - 1] {
            return 0.0;
        }
        let i = ts.partition_point(|&x| x <= t) - 1;
        let s = (t - ts[i]) / (ts[i + 1] - ts[i]);
        fs[i] + s * (fs[i + 1] - fs[i])
    }

    /// One apex-to-apex step of the daslip leg (actuator fraction 0.1, damping `d` s): the
    /// next apex (m, m/s) and the damper's and actuator's work (J).
    pub fn step(
        k: f64,
        d: f64,
        nominal: &(Vec<f64>, Vec<f64>),
        h: f64,
        v: f64,
        alpha: f64,
    ) -> (f64, f64, f64, f64) {
        let (ts, fs) = nominal;
        let rest = 0.9 * L0;
        let c = d * k;
        let f = |y: &[f64; 8]| {
            // x, y (foot at the origin), vx, vy, la, wa, wd, t.
            let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
            let spring = -k * ((l - y[4]) - rest);
            let act = interp(ts, fs, y[7]);
            let la_rate = -(spring - act) / c;
            let q = spring / (MASS * l);
            [
                y[2],
                y[3],
                q * y[0],
                q * y[1] - G,
                la_rate,
                act * la_rate,
                (spring - act) * la_rate,
                1.0,
            ]
        };
        let g = |y: &[f64; 8]| (y[0] * y[0] + y[1] * y[1]).sqrt() - y[4] - rest;
        // The flight down to the touchdown height l0 cos(alpha), in closed form.
        let y0 = [
            -L0 * alpha.sin(),
            L0 * alpha.cos(),
            v,
            -(2.0 * G * (h - L0 * alpha.cos())).sqrt(),
            0.1 * L0,
            0.0,
            0.0,
            0.0,
        ];
        let lo = to_event(&f, &g, y0, |_| {});
        // The flight up to the apex.
        let apex = lo[1] + lo[3] * lo[3] / (2.0 * G);
        (apex, lo[2], lo[6], lo[5])
    }
}

#[test]
fn daslip_steps_match_an_independent_rk4_of_vibly_s_equations() {
    let big_k = nominal_k();
    let k = big_k * MASS * G / L0;
    let nominal = rk4_daslip::nominal_force(k, APEX_HEIGHT_M, APEX_SPEED_M_S);
    let energy = MASS * G * L0;
    for d in [0.01, 0.1] {
        let stance = daslip(big_k, d, tight());
        for &(h, v, a) in &[
            (APEX_HEIGHT_M, APEX_SPEED_M_S, ALPHA),
            (0.21, 2.4, 0.55),
            (0.18, 3.0, 0.62),
            (0.25, 2.0, 0.50),
        ] {
            let (want_h, want_v, want_wd, want_wa) = rk4_daslip::step(k, d, &nominal, h, v, a);
            let map = ApexMap::new(stance, Leg { k: big_k, alpha: a }, 1.0);
            let start = Apex {
                height: h / L0,
                speed: v / speed_scale(),
            };
            let hop = map.hop(&start).unwrap();
            let w = hop.lift_off.work.unwrap();
            let (got_h, got_v) = (hop.apex.height * L0, hop.apex.speed * speed_scale());
            assert!(
                (got_h - want_h).abs() < 1e-8 && (got_v - want_v).abs() < 1e-8,
                "D = {d}, ({h}, {v}, {a}): hopsim ({got_h}, {got_v}), rk4 ({want_h}, {want_v})"
            );
            assert!(
                (w.damper * energy - want_wd).abs() < 1e-8
                    && (w.actuator * energy - want_wa).abs() < 1e-8,
                "D = {d}: work ({}, {}) against ({want_wd}, {want_wa})",
                w.damper * energy,
                w.actuator * energy
            );
        }
    }
}

/// The vertical hop of the damped leg without thrust, in closed form: with `u = Y - (1 - 1/K)`
/// the stance is `u'' + c u' + K u = 0`, `u(0) = 1/K`, `u'(0) = -V_Y`; the leg force is
/// `F = 1 - K u - c u'`; lift-off where it falls through zero.
fn damped_vertical_hop(k: f64, c: f64, vy: f64) -> (f64, f64, f64) {
    let w = (k - c * c / 4.0).sqrt();
    let (a, b) = (1.0 / k, (-vy + c / (2.0 * k)) / w);
    let u = |t: f64| (-c * t / 2.0).exp() * (a * (w * t).cos() + b * (w * t).sin());
    let du = |t: f64| {
        (-c * t / 2.0).exp()
            * ((-c / 2.0 * a + b * w) * (w * t).cos() + (-c / 2.0 * b - a * w) * (w * t).sin())
    };
    let force = |t: f64| 1.0 - k * u(t) - c * du(t);
    // The first fall of the force through zero: scan, then bisect.
    let dt = 1e-4;
    let mut t = dt;
    while force(t) > 0.0 {
        t += dt;
    }
    let (mut lo, mut hi) = (t - dt, t);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if force(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t = 0.5 * (lo + hi);
    (t, 1.0 - 1.0 / k + u(t), du(t))
}

#[test]
fn the_damped_vertical_hop_is_the_damped_oscillator() {
    for (k, c, vy) in [(20.0, 0.5, 1.2), (30.0, 2.0, 0.8), (15.0, 1.0, 1.5)] {
        let (t, y, v) = damped_vertical_hop(k, c, vy);
        let stance = NumericalStance {
            tolerances: tight(),
            law: LegLaw::Damped(DampedLeg::new(c, 0.0).unwrap()),
            ..NumericalStance::default()
        };
        let lo = stance
            .rest_length_return(k, &Touchdown::new(0.0, vy, 0.0))
            .unwrap();
        assert!(
            (lo.duration - t).abs() < 1e-9
                && (lo.state.y - y).abs() < 1e-9
                && (lo.state.vy - v).abs() < 1e-9,
            "K {k}, c {c}: ({}, {}, {}) against ({t}, {y}, {v})",
            lo.duration,
            lo.state.y,
            lo.state.vy
        );
        // The leg lifts off short of its rest length (the damper pulls it back).
        assert!(lo.state.y < 1.0 && lo.state.x.abs() < 1e-12);
        // The damper took the energy the body lost.
        let w = lo.work.unwrap();
        let e0 = Touchdown::new(0.0, vy, 0.0).state().flight_energy();
        assert!((lo.state.flight_energy() - e0 - w.damper).abs() < 1e-10);
        assert_eq!(w.actuator, 0.0);
    }
}

#[test]
fn an_overdamped_leg_never_lifts_off() {
    let stance = NumericalStance {
        law: LegLaw::Damped(DampedLeg::new(50.0, 0.0).unwrap()),
        ..NumericalStance::default()
    };
    assert_eq!(
        stance.rest_length_return(20.0, &Touchdown::new(0.0, 1.0, 0.0)),
        Err(Failure::NoLiftOff)
    );
}

#[test]
fn an_undamped_damped_leg_is_the_linear_spring() {
    let td = Touchdown::new(1.6, 0.245, 0.5);
    let a = NumericalStance {
        tolerances: tight(),
        ..NumericalStance::default()
    }
    .stance(15.493, &td)
    .unwrap();
    let b = NumericalStance {
        tolerances: tight(),
        law: LegLaw::Damped(DampedLeg::new(0.0, 0.0).unwrap()),
        ..NumericalStance::default()
    }
    .stance(15.493, &td)
    .unwrap();
    for (x, y) in [
        (a.duration, b.duration),
        (a.state.vx, b.state.vx),
        (a.state.vy, b.state.vy),
        (a.max_compression, b.max_compression),
    ] {
        assert!((x - y).abs() < 1e-10, "{x} against {y}");
    }
}

#[test]
fn thrust_puts_energy_back() {
    let td = Touchdown::new(1.6, 0.4, 0.5);
    let gain = |thrust: f64| {
        let lo = NumericalStance {
            law: LegLaw::Damped(DampedLeg::new(0.5, thrust).unwrap()),
            ..NumericalStance::default()
        }
        .stance(20.0, &td)
        .unwrap();
        let w = lo.work.unwrap();
        (
            w.actuator,
            lo.state.flight_energy() - td.state().flight_energy(),
        )
    };
    let (w0, e0) = gain(0.0);
    let (w1, e1) = gain(0.03);
    assert_eq!(w0, 0.0);
    assert!(e0 < 0.0, "damping alone loses energy: {e0}");
    assert!(
        w1 > 0.0 && e1 > e0,
        "thrust: work {w1}, change {e1} against {e0}"
    );
}

#[test]
fn full_state_eigenvalues_of_the_damped_leg_are_those_of_central_differences() {
    // The lossy robot's balanced gait (scenarios/lossy_robot.toml), dimensionless: 20 kg,
    // l0 0.6 m, k 8.2 kN/m, c 20 N s/m, thrust 1 cm, alpha 20 deg.
    use hopsim::apex::full_state::{search_from, FullStateOptions};
    let (m, l0) = (20.0, 0.6);
    let k = 8200.0 * l0 / (m * G);
    let c = 20.0 / (m * (G / l0).sqrt());
    let stance = NumericalStance {
        tolerances: tight(),
        law: LegLaw::Damped(DampedLeg::new(c, 0.01 / l0).unwrap()),
        ..NumericalStance::default()
    };
    let start = Apex {
        height: 0.5734480062005104 / l0,
        speed: 3.133669758786414 / (G * l0).sqrt(),
    };
    let map = ApexMap::new(
        stance,
        Leg {
            k,
            alpha: 20f64.to_radians(),
        },
        start.energy(),
    );
    let opts = FullStateOptions {
        map_noise: 1e-13,
        ..FullStateOptions::default()
    };
    let r = search_from(&map, &[start], &opts);
    let p = r
        .fixed_points
        .iter()
        .min_by(|a, b| {
            let d = |p: &&hopsim::apex::full_state::FullStateFixedPoint| {
                (p.apex.height - start.height).hypot(p.apex.speed - start.speed)
            };
            d(a).total_cmp(&d(b))
        })
        .expect("the balanced gait");
    assert!((p.apex.height - start.height).abs() < 1e-7, "{p:?}");
    // An independent Jacobian: plain central differences of the map at h = 1e-5.
    let h = 1e-5;
    let n = |y: f64, v: f64| {
        let a = map
            .next_apex(&Apex {
                height: y,
                speed: v,
            })
            .unwrap();
        [a.height, a.speed]
    };
    let (y, v) = (p.apex.height, p.apex.speed);
    let (a, b) = (n(y + h, v), n(y - h, v));
    let (c1, d) = (n(y, v + h), n(y, v - h));
    let j = [
        [(a[0] - b[0]) / (2.0 * h), (c1[0] - d[0]) / (2.0 * h)],
        [(a[1] - b[1]) / (2.0 * h), (c1[1] - d[1]) / (2.0 * h)],
    ];
    let (tr, det) = (j[0][0] + j[1][1], j[0][0] * j[1][1] - j[0][1] * j[1][0]);
    let disc = tr * tr / 4.0 - det;
    assert!(disc > 0.0, "real eigenvalues here");
    let mut want = [tr / 2.0 + disc.sqrt(), tr / 2.0 - disc.sqrt()];
    want.sort_by(|x, y| y.abs().total_cmp(&x.abs()));
    for (got, want) in p.eigenvalues.iter().zip(want) {
        assert!(
            (got[0] - want).abs() < 1e-6 && got[1] == 0.0,
            "{:?} against {want:?}",
            p.eigenvalues
        );
    }
    // The damper and the thrust balance there, weakly unstably.
    assert!(p.eigenvalues[0][0] > 1.0 && p.eigenvalues[0][0] < 1.1 && !p.stable);
}

#[test]
fn the_guinea_fowl_scenario_has_the_periodic_stiffness() {
    let s = hopsim::scenario::Scenario::from_file(std::path::Path::new(
        "scenarios/guineafowl_daslip.toml",
    ))
    .unwrap();
    let td = s.touchdown();
    let k_star = hopsim::bvp::solve(&td, &NumericalStance::default())
        .unwrap()
        .k_star;
    let k = match s.stiffness {
        hopsim::scenario::Stiffness::Dimensionless(k) => k,
        other => panic!("{other:?}"),
    };
    assert!((k - k_star).abs() < 1e-8 * k_star, "{k} against {k_star}");
    assert!((k - nominal_k()).abs() < 1e-8 * k);
}
