use hopsim::integrate::Backend;
use hopsim::model::{alpha_from_horizontal_deg, Apex, Body};
use hopsim::sim::{hop, Leg};
use hopsim::stance::NumericalStance;
use std::time::Instant;
fn main() {
    let body = Body::new(80.0, 1.0);
    let leg = Leg {
        k: body.dimensionless_stiffness(20000.0),
        alpha: alpha_from_horizontal_deg(68.0),
    };
    let apex = Apex {
        height: 1.0,
        speed: body.froude(5.0),
    };
    for backend in [Backend::Native, Backend::OdeSolvers] {
        let s = NumericalStance {
            backend,
            ..NumericalStance::default()
        }
        .for_maps();
        let h = hop(&s, leg, &apex).unwrap();
        println!("{:?} {:?} {:?}", backend, h.apex, h.lift_off.stats);
        let n = 20000;
        let mut best = f64::MAX;
        let mut acc = 0.0;
        for _ in 0..15 {
            let t = Instant::now();
            for i in 0..n {
                let a = Apex {
                    height: 1.0 + 1e-9 * (i % 7) as f64,
                    ..apex
                };
                acc += hop(&s, leg, &a).unwrap().apex.height;
            }
            best = best.min(t.elapsed().as_secs_f64() / n as f64 * 1e6);
        }
        println!("{:.3} us/hop min ({acc})", best);
    }
}
