//! The work of the Python benchmark (`python/benchmarks/bench.py`) done by the library alone:
//! `P_e` at N apex heights with `par_map`, and a stability chart of n x n cells with `sweep`,
//! at the Seyfarth et al. (2002) setting. Prints the best of R wall-clock times as JSON, for
//! the benchmark to compare with the binding's.
//!
//! `cargo run --release -p hopsim-timing -- [POINTS] [GRID] [REPEAT]` (defaults 10000 201 5).

use hopsim::apex::{
    linspace, par_map, sweep, ApexMap, Criterion, CriterionMeasure, Grid, SweepOptions,
};
use hopsim::model::{alpha_from_horizontal_deg, Failure};
use hopsim::reference::seyfarth2002;
use hopsim::stance::NumericalStance;
use std::time::Instant;

/// CPU time of the process so far (all threads), in seconds.
fn cpu_time() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec for the call to write.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

/// The best of `repeat` wall-clock times and the best of their CPU times of `f`, in seconds.
fn best<T>(repeat: usize, mut f: impl FnMut() -> T) -> (f64, f64) {
    (0..repeat)
        .map(|_| {
            let (t, c) = (Instant::now(), cpu_time());
            std::hint::black_box(f());
            (t.elapsed().as_secs_f64(), cpu_time() - c)
        })
        .fold((f64::INFINITY, f64::INFINITY), |a, b| {
            (a.0.min(b.0), a.1.min(b.1))
        })
}

fn main() {
    let arg = |i: usize, default: usize| -> usize {
        std::env::args()
            .nth(i)
            .map(|a| a.parse().expect("arguments: POINTS GRID REPEAT (integers)"))
            .unwrap_or(default)
    };
    let (points, n, repeat) = (arg(1, 10_000), arg(2, 201), arg(3, 5));
    let s = seyfarth2002();
    let map = ApexMap::new(NumericalStance::default(), s.leg, s.energy());
    let (lo, hi) = map
        .range()
        .expect("the Seyfarth setting has an admissible range");
    // The benchmark's points: evenly spaced strictly inside the admissible range.
    let ys: Vec<f64> = linspace(lo, hi, points + 2)[1..=points].to_vec();
    let apex_map = best(repeat, || {
        let out: Vec<Result<f64, Failure>> = par_map(&ys, |&y| map.next_height(y), &());
        let values: Vec<f64> = out
            .iter()
            .map(|r| *r.as_ref().unwrap_or(&f64::NAN))
            .collect();
        values
    });

    let ks = linspace(5e3, 50e3, n)
        .into_iter()
        .map(|k| s.body.dimensionless_stiffness(k))
        .collect();
    let alphas = linspace(50.0, 80.0, n)
        .into_iter()
        .map(alpha_from_horizontal_deg)
        .collect();
    let grid = Grid::new(ks, alphas);
    let measure = CriterionMeasure::new(Criterion::Steps, 24);
    let opts = SweepOptions::new(s.start);
    let stability = best(repeat, || {
        sweep(NumericalStance::default(), &grid, &opts, &measure, &())
    });
    println!(
        "{{\"points\": {points}, \"grid\": {n}, \"repeat\": {repeat}, \"threads\": {}, \
         \"apex_map_s\": {}, \"apex_map_cpu_s\": {}, \
         \"stability_s\": {}, \"stability_cpu_s\": {}}}",
        rayon_threads(),
        apex_map.0,
        apex_map.1,
        stability.0,
        stability.1
    );
}

/// Threads of the global pool (`RAYON_NUM_THREADS` or one per core).
fn rayon_threads() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}
