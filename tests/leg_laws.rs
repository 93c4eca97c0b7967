//! The leg force laws other than the linear spring, checked against what is independent of
//! their code: the segmented leg as a linkage (its force by virtual work), a fixed-step RK4 of
//! the stance with its own event search, a peer implementation (vibly's `nslip`, run side by
//! side: `tests/data/nslip_peer.csv`), the conservation of energy, and the qualitative results
//! of Rummel & Seyfarth (2008); the table law against the linear spring it samples.

use hopsim::apex::{ApexMap, FixedPointOptions};
use hopsim::integrate::Tolerances;
use hopsim::model::{Apex, Failure, Leg, Touchdown};
use hopsim::stance::{LegForce, NumericalStance, SegmentedLeg, StanceModel, TableLeg};

const G: f64 = 9.81;

/// The segmented leg as a linkage: thigh from the hip at angle `theta` (from the leg axis),
/// shank from the knee at the knee angle `beta`; its length by the positions of the joints,
/// and its derivative by a dual number (value, d/dbeta) carried through the geometry.
mod linkage {
    #[derive(Clone, Copy)]
    pub struct Dual(pub f64, pub f64);

    impl Dual {
        fn sin(self) -> Dual {
            Dual(self.0.sin(), self.1 * self.0.cos())
        }
        fn cos(self) -> Dual {
            Dual(self.0.cos(), -self.1 * self.0.sin())
        }
        fn sqrt(self) -> Dual {
            let r = self.0.sqrt();
            Dual(r, self.1 / (2.0 * r))
        }
        fn add(self, o: Dual) -> Dual {
            Dual(self.0 + o.0, self.1 + o.1)
        }
        fn mul(self, o: Dual) -> Dual {
            Dual(self.0 * o.0, self.1 * o.0 + self.0 * o.1)
        }
        fn scale(self, a: f64) -> Dual {
            Dual(a * self.0, a * self.1)
        }
    }

    /// Hip-to-foot distance and its derivative in `beta`, for segments `l1` and `l2`: the
    /// thigh points along the x axis, the shank turns back by `pi - beta` at the knee.
    pub fn length(l1: f64, l2: f64, beta: f64) -> (f64, f64) {
        let b = Dual(beta, 1.0);
        let turn = Dual(std::f64::consts::PI, 0.0).add(b.scale(-1.0));
        let (kx, ky) = (Dual(l1, 0.0), Dual(0.0, 0.0));
        let fx = kx.add(turn.cos().scale(l2));
        let fy = ky.add(turn.sin().scale(l2));
        let d = fx.mul(fx).add(fy.mul(fy)).sqrt();
        (d.0, d.1)
    }

    /// The knee angle at which the linkage has length `l`, by Newton's method on
    /// [`length`] from a bent knee.
    pub fn knee_angle(l1: f64, l2: f64, l: f64) -> f64 {
        let mut beta = 1.5;
        for _ in 0..100 {
            let (len, slope) = length(l1, l2, beta);
            let step = (len - l) / slope;
            beta -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        beta
    }
}

/// The linkage of a segmented leg with the rest knee angle `beta0` and rest length 1: its
/// segment length (the rest length at `beta0`, by bisection on the linkage), and its leg
/// force by virtual work, `F = tau / (dL/dbeta)` with `tau = c (beta0 - beta)` and `c` so that
/// `F(0.9) = 0.1 K`.
struct Linkage {
    beta0: f64,
    l1: f64,
    c_per_k: f64,
}

impl Linkage {
    fn new(beta0: f64) -> Linkage {
        let (mut lo, mut hi) = (0.5, 10.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if linkage::length(mid, mid, beta0).0 > 1.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let mut leg = Linkage {
            beta0,
            l1: 0.5 * (lo + hi),
            c_per_k: 1.0,
        };
        leg.c_per_k = 0.1 / leg.force(1.0, 0.9);
        leg
    }

    fn force(&self, k: f64, l: f64) -> f64 {
        let beta = linkage::knee_angle(self.l1, self.l1, l);
        let (_, dl_dbeta) = linkage::length(self.l1, self.l1, beta);
        k * self.c_per_k * (self.beta0 - beta) / dl_dbeta
    }
}

#[test]
fn the_segmented_force_is_that_of_the_linkage_by_virtual_work() {
    for deg in [120.0, 150.0, 170.0, 175.0] {
        let law = SegmentedLeg::from_degrees(deg).unwrap();
        let link = Linkage::new(deg.to_radians());
        assert!((law.segment() - link.l1).abs() < 1e-14, "{deg}: segment");
        let k = 25.484;
        for c in [0.001, 0.01, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7] {
            let (a, b) = (law.force(k, c), link.force(k, 1.0 - c));
            assert!(
                (a - b).abs() < 1e-12 * b.abs().max(1.0),
                "{deg} deg, c = {c}: law {a} against linkage {b}"
            );
            let knee = law.joint_angle(c).unwrap();
            let want = linkage::knee_angle(link.l1, link.l1, 1.0 - c);
            assert!((knee - want).abs() < 1e-12, "{deg} deg, c = {c}: knee");
        }
    }
}

/// A plain fixed-step RK4 of the stance `X'' = (F(L) / L) X`, `Y'' = (F(L) / L) Y - 1` with
/// the linkage's force, lift-off located by bisection on the RK4 step from the last point
/// before the leg regains its rest length: (duration, lift-off state).
fn rk4_stance(link: &Linkage, k: f64, td: &Touchdown, h: f64) -> (f64, [f64; 4]) {
    let f = |y: &[f64; 4]| {
        let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
        let q = if l < 1.0 { link.force(k, l) / l } else { 0.0 };
        [y[2], y[3], q * y[0], q * y[1] - 1.0]
    };
    let step = |y: &[f64; 4], h: f64| {
        let add = |a: &[f64; 4], b: &[f64; 4], s: f64| {
            [
                a[0] + s * b[0],
                a[1] + s * b[1],
                a[2] + s * b[2],
                a[3] + s * b[3],
            ]
        };
        let k1 = f(y);
        let k2 = f(&add(y, &k1, h / 2.0));
        let k3 = f(&add(y, &k2, h / 2.0));
        let k4 = f(&add(y, &k3, h));
        let mut out = *y;
        for i in 0..4 {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    };
    let s = td.state();
    let mut y = [s.x, s.y, s.vx, s.vy];
    let mut t = 0.0;
    let len2 = |y: &[f64; 4]| y[0] * y[0] + y[1] * y[1];
    loop {
        let next = step(&y, h);
        if t > 0.0 && len2(&next) >= 1.0 {
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if len2(&step(&y, mid)) >= 1.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return (t + hi, step(&y, hi));
        }
        y = next;
        t += h;
        assert!(t < 10.0, "no lift-off");
    }
}

fn segmented(tolerances: Tolerances) -> NumericalStance {
    NumericalStance {
        tolerances,
        law: SegmentedLeg::default().into(),
        ..NumericalStance::default()
    }
}

#[test]
fn a_segmented_stance_agrees_with_rk4_and_conserves_energy() {
    let link = Linkage::new(170f64.to_radians());
    let k = 20_000.0 / (80.0 * G);
    for (vx, vy, alpha_deg) in [(1.6, 0.5, 28.0), (2.2, 0.3, 24.0), (1.0, 0.8, 20.0)] {
        let td = Touchdown::new(vx, vy, f64::to_radians(alpha_deg));
        let lo = segmented(Tolerances::default()).stance(k, &td).unwrap();
        assert!(
            lo.energy_drift.abs() < 1e-9,
            "{vx} {vy}: drift {}",
            lo.energy_drift
        );
        let (t, y) = rk4_stance(&link, k, &td, 1e-4);
        let d = [
            lo.duration - t,
            lo.state.x - y[0],
            lo.state.vx - y[2],
            lo.state.vy - y[3],
        ];
        assert!(d.iter().all(|d| d.abs() < 1e-9), "{vx} {vy}: {d:?}");
    }
}

#[test]
fn a_knee_that_folds_is_the_named_failure() {
    // Straight down onto a nearly vertical leg, fast: the force of the segmented leg is
    // bounded (by 3.5 body weights at K = 20), so the knee folds flat (below 10 deg) before
    // the body stops.
    let td = Touchdown::new(0.05, 4.0, 0.01);
    let s = segmented(Tolerances::default());
    assert_eq!(s.stance(20.0, &td), Err(Failure::KneeFolded));
    // The linear spring of the same secant stiffness stops the body.
    assert!(NumericalStance::default().stance(20.0, &td).is_ok());
    assert_eq!(Failure::KneeFolded.name(), "knee_folded");
}

/// vibly's `nslip` at rtol = atol = 1e-12 (DOP853), one apex-to-apex step each: 80 kg, l0 = 1
/// m, knee at 170 deg, c for F(0.9 l0) = 2000 N (`scripts/peer/nslip_apex_map.py`).
#[test]
fn the_segmented_map_agrees_with_vibly_nslip() {
    let text = include_str!("data/nslip_peer.csv");
    let k = 20_000.0 / (80.0 * G);
    let v = G.sqrt();
    let tight = Tolerances {
        rtol: 1e-12,
        atol: 1e-12,
    };
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (y0, vx0, alpha_deg, y1, vx1, tc) = (f[0], f[1], f[2], f[3], f[4], f[5]);
        let leg = Leg {
            k,
            alpha: alpha_deg.to_radians(),
        };
        let start = Apex {
            height: y0,
            speed: vx0 / v,
        };
        let map = ApexMap::new(segmented(tight), leg, start.energy());
        let hop = map.hop(&start).unwrap();
        let d = [
            hop.apex.height - y1,
            hop.apex.speed * v - vx1,
            hop.lift_off.duration / v - tc,
        ];
        assert!(
            d.iter().all(|d| d.abs() < 1e-8),
            "{line}: hopsim against vibly {d:?}"
        );
        rows += 1;
    }
    assert_eq!(rows, 24);
}

/// The stable landing angles (degrees from the horizontal, in steps of 0.25) of the leg
/// `stance` at K = 25.48 (20 kN/m for 80 kg and 1 m), starting at a 1 m apex at `speed` m/s.
fn stable_angles(stance: NumericalStance, speed: f64) -> Vec<f64> {
    let k = 20_000.0 / (80.0 * G);
    let start = Apex {
        height: 1.0,
        speed: speed / G.sqrt(),
    };
    (0..=160)
        .map(|i| 45.0 + 0.25 * i as f64)
        .filter(|alpha0: &f64| {
            let leg = Leg {
                k,
                alpha: (90.0 - alpha0).to_radians(),
            };
            ApexMap::new(stance, leg, start.energy())
                .fixed_points(&FixedPointOptions::default())
                .fixed_points
                .iter()
                .any(|p| p.stable)
        })
        .collect()
}

/// Rummel & Seyfarth (2008): at 5 m/s the segmented leg is self-stable over a band of landing
/// angles several times as wide as the linear leg of the same secant stiffness (about 17
/// against 2 degrees), and it runs self-stably at speeds where the linear leg does not.
#[test]
fn the_segmented_leg_widens_the_stable_band_and_lowers_the_least_speed() {
    let linear = NumericalStance::default();
    let seg = segmented(Tolerances::default());
    let width = |a: &[f64]| a.last().unwrap() - a.first().unwrap() + 0.25;
    let (l5, s5) = (stable_angles(linear, 5.0), stable_angles(seg, 5.0));
    let (wl, ws) = (width(&l5), width(&s5));
    assert!((1.5..=3.5).contains(&wl), "linear band at 5 m/s: {wl} deg");
    assert!(
        (14.0..=19.0).contains(&ws),
        "segmented band at 5 m/s: {ws} deg"
    );
    assert!(ws > 4.0 * wl, "{ws} against {wl}");
    // At 3 m/s the linear leg has no stable landing angle; the segmented one has.
    assert!(stable_angles(linear, 3.0).is_empty());
    assert!(!stable_angles(seg, 3.0).is_empty());
}

#[test]
fn a_table_of_the_linear_spring_gives_the_linear_results() {
    // The linear spring of K = 25.48 sampled every 2 % of compression to 40 %.
    let k = 20_000.0 / (80.0 * G);
    let points: Vec<(f64, f64)> = (0..=20)
        .map(|i| (0.02 * i as f64, k * 0.02 * i as f64))
        .collect();
    let table = TableLeg::new(&points).unwrap();
    assert!((table.own_stiffness() - k).abs() < 1e-12 * k);
    let tabled = NumericalStance {
        law: table.into(),
        ..NumericalStance::default()
    };
    let start = Apex {
        height: 1.0,
        speed: 5.0 / G.sqrt(),
    };
    let leg = Leg {
        k,
        alpha: 22f64.to_radians(),
    };
    let (a, b) = (
        ApexMap::new(NumericalStance::default(), leg, start.energy()),
        ApexMap::new(tabled, leg, start.energy()),
    );
    let (ha, hb) = (a.hop(&start).unwrap(), b.hop(&start).unwrap());
    assert!((ha.apex.height - hb.apex.height).abs() < 1e-6);
    assert!((ha.lift_off.duration - hb.lift_off.duration).abs() < 1e-6);
    let opts = FixedPointOptions::default();
    let (fa, fb) = (a.fixed_points(&opts), b.fixed_points(&opts));
    assert_eq!(fa.fixed_points.len(), fb.fixed_points.len());
    for (p, q) in fa.fixed_points.iter().zip(&fb.fixed_points) {
        assert!((p.apex_height - q.apex_height).abs() < 1e-6, "{p:?} {q:?}");
        assert!((p.slope - q.slope).abs() < 1e-6, "{p:?} {q:?}");
        assert_eq!(p.stable, q.stable);
    }
    // Beyond its last point the table is no longer the leg: a named failure.
    let short: Vec<(f64, f64)> = points[..6].to_vec();
    let beyond = NumericalStance {
        law: TableLeg::new(&short).unwrap().into(),
        ..NumericalStance::default()
    };
    let td = Touchdown::new(1.6, 0.9, 0.4);
    assert_eq!(beyond.stance(k, &td), Err(Failure::BeyondForceTable));
}
