//! The stable region of the Seyfarth et al. (2002) runner over k 5-50 kN/m and alpha0 50-80
//! deg (fixed points of the apex map), printed as a character map: `cargo run --example sweep`.

use hopsim::apex::{linspace, sweep, FixedPointsMeasure, Grid, SweepOptions};
use hopsim::model::alpha_from_horizontal_deg;
use hopsim::stance::NumericalStance;

fn main() {
    let s = hopsim::reference::seyfarth2002();
    let k_kn = linspace(5.0, 50.0, 46);
    let alpha0_deg = linspace(50.0, 80.0, 31);
    let grid = Grid::new(
        k_kn.iter()
            .map(|k| s.body.dimensionless_stiffness(1e3 * k))
            .collect(),
        alpha0_deg
            .iter()
            .map(|&a| alpha_from_horizontal_deg(a))
            .collect(),
    );
    let measure = FixedPointsMeasure::default();
    let r = sweep(
        NumericalStance::default(),
        &grid,
        &SweepOptions::new(s.start),
        &measure,
        &(),
    );
    let mask = r.stable_mask(&measure);
    for (i, a) in alpha0_deg.iter().enumerate().rev() {
        let row: String = (0..k_kn.len())
            .map(|j| if mask[r.index(i, j)] { '#' } else { '.' })
            .collect();
        println!("alpha0 {a:4.1} deg  {row}");
    }
    println!(
        "k from 5 to 50 kN/m; {} stable cells",
        mask.iter().filter(|&&m| m).count()
    );
}
