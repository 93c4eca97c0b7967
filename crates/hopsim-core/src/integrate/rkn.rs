//! One step of Dormand, El-Mikkawy & Prince's RKN12(10) Runge–Kutta–Nyström pair, for
//! second-order systems whose accelerations depend on the positions only: 16 new evaluations,
//! a 12th-order solution and a 10th-order error estimate, written out for a state
//! `(q0, q1, q0', q1')` so that no step allocates. Only the accelerations `f[2], f[3]` of an
//! evaluation are used.

use super::method::{root11, LaneMethod, Method, Rkn12, Stepper};
use super::rkn12_tableau as tab;
use super::step::{scale, LaneStages};
use super::{Rhs, Tolerances, Vec4};

/// The state at which stage `$s` evaluates: positions `q + c_s h q' + h^2 sum_j a_sj g_j`
/// over the listed earlier stages (accelerations `g_j = k_j[2..4]`), velocities those of `y`
/// (not used by the system). The newest stage `$last` is added last, on its own, so that the
/// stage waits for one product and one sum.
macro_rules! position {
    ($y:expr, $h:expr, $k:expr, $s:literal; $($j:literal),* ; $last:literal) => {{
        let h2 = $h * $h;
        let h_last = h2 * tab::A[$s][$last];
        let hc = $h * tab::C[$s];
        let mut out = $y;
        for d in 0..2 {
            #[allow(unused_mut)]
            let mut acc = 0.0;
            $( acc += tab::A[$s][$j] * $k[$j][d + 2]; )*
            out[d] = ($y[d] + hc * $y[d + 2] + h2 * acc) + h_last * $k[$last][d + 2];
        }
        out
    }};
}

/// Calls `$stage!(s; earlier...; last)` for the 16 stages after the first, with the stages
/// whose weight is not zero.
macro_rules! each_stage {
    ($stage:ident) => {
        $stage!(1; ; 0);
        $stage!(2; 0; 1);
        $stage!(3; 0, 1; 2);
        $stage!(4; 0, 2; 3);
        $stage!(5; 0, 2, 3; 4);
        $stage!(6; 0, 2, 3, 4; 5);
        $stage!(7; 0, 3, 4, 5; 6);
        $stage!(8; 0, 2, 3, 4, 5, 6; 7);
        $stage!(9; 0, 2, 3, 4, 5, 6, 7; 8);
        $stage!(10; 0, 2, 3, 4, 5, 6, 7, 8; 9);
        $stage!(11; 0, 2, 3, 4, 5, 6, 7, 8, 9; 10);
        $stage!(12; 0, 2, 3, 4, 5, 6, 7, 8, 9, 10; 11);
        $stage!(13; 0, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11; 12);
        $stage!(14; 0, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12; 13);
        $stage!(15; 0, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13; 14);
        $stage!(16; 0, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13; 14);
    };
}

/// The 17 stages of one step of size `h` from `y` with `f = f(y)`, into `k` (16 evaluations).
#[inline(always)]
fn stages<S: Rhs + ?Sized>(sys: &S, y: &Vec4, f: &Vec4, h: f64, k: &mut [Vec4; 17]) {
    k[0] = *f;
    macro_rules! stage {
        ($s:literal; $($j:literal),* ; $last:literal) => {
            k[$s] = sys.rhs(&position!(*y, h, k, $s; $($j),* ; $last));
        };
    }
    each_stage!(stage);
}

/// `sum_i w_i g_i` for component `d` of the accelerations, over the stages of the weights
/// `w` that are not zero (the first and 7th to 17th).
#[inline(always)]
fn weighted(w: &[f64; 17], k: &[Vec4; 17], d: usize) -> f64 {
    let mut s = w[0] * k[0][d + 2];
    for i in 6..17 {
        s += w[i] * k[i][d + 2];
    }
    s
}

/// The 12th-order new state and the error estimate (12th- minus 10th-order) of a step of size
/// `h` from `y` whose stages are `k`.
#[inline(always)]
fn combine(y: &Vec4, h: f64, k: &[Vec4; 17]) -> (Vec4, Vec4) {
    let h2 = h * h;
    let mut y_new = [0.0; 4];
    let mut e = [0.0; 4];
    for d in 0..2 {
        y_new[d] = y[d] + h * y[d + 2] + h2 * weighted(&tab::B, k, d);
        y_new[d + 2] = y[d + 2] + h * weighted(&tab::BP, k, d);
        e[d] = h2 * weighted(&tab::BT, k, d);
        e[d + 2] = h * weighted(&tab::BPT, k, d);
    }
    (y_new, e)
}

/// The root-mean-square of the error `e` scaled by `atol + rtol max(|y|, |y_new|)`; the step
/// is acceptable when it is <= 1.
#[inline(always)]
fn scaled_error(y: &Vec4, y_new: &Vec4, e: &Vec4, tol: &Tolerances) -> f64 {
    let mut sum = 0.0;
    for i in 0..4 {
        let sc = scale(tol, y[i].abs().max(y_new[i].abs()));
        sum += (e[i] / sc).powi(2);
    }
    (0.25 * sum).sqrt()
}

/// One RKN12(10) step of size `h` (no error estimate): 16 evaluations.
pub fn rkn12_step<S: Rhs + ?Sized>(sys: &S, y: &Vec4, f: &Vec4, h: f64) -> Vec4 {
    let mut k = [[0.0; 4]; 17];
    stages(sys, y, f, h, &mut k);
    combine(y, h, &k).0
}

impl Method for Rkn12 {
    const TRIAL_EVALUATIONS: u32 = 16;
    /// Its steps are two to three times DOP853's at the same tolerance: starting at twice the
    /// hint saves the rejected step that growing from DOP853's first step costs.
    const HINT_SCALE: f64 = 2.0;
    const JERK_FINISH: bool = true;

    /// `err^(1/11)` (the estimate is that of the 10th-order solution), by [`root11`].
    #[inline(always)]
    fn error_root(err: f64) -> f64 {
        root11(err)
    }
}

impl Stepper<4> for Rkn12 {
    /// One step of size `h` from `y` with `f = f(y)`: the new state and its scaled error (16
    /// evaluations).
    #[inline(always)]
    fn trial<S: Rhs + ?Sized>(
        sys: &S,
        y: &Vec4,
        f: &Vec4,
        h: f64,
        tol: &Tolerances,
    ) -> (Vec4, f64) {
        let mut k = [[0.0; 4]; 17];
        stages(sys, y, f, h, &mut k);
        let (y_new, e) = combine(y, h, &k);
        (y_new, scaled_error(y, &y_new, &e, tol))
    }

    #[inline(always)]
    fn step<S: Rhs + ?Sized>(sys: &S, y: &Vec4, f: &Vec4, h: f64) -> Vec4 {
        rkn12_step(sys, y, f, h)
    }
}

impl LaneMethod for Rkn12 {
    /// The trials of `L` independent steps at once, the stages of every lane before the next
    /// stage (so that the lanes' dependent chains overlap), with `room` for the stages: each
    /// lane's result equal to the bit to that of [`trial`](Self::trial).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn trial_lanes<S: Rhs, const L: usize>(
        sys: &[S; L],
        y: &[Vec4; L],
        f: &[Vec4; L],
        h: &[f64; L],
        tol: &Tolerances,
        room: &mut LaneStages<L>,
    ) -> [(Vec4, f64); L] {
        for l in 0..L {
            room[l][0] = f[l];
        }
        macro_rules! stage {
            ($s:literal; $($j:literal),* ; $last:literal) => {
                for l in 0..L {
                    room[l][$s] = sys[l].rhs(&position!(y[l], h[l], room[l], $s; $($j),* ; $last));
                }
            };
        }
        each_stage!(stage);
        let mut out = [([0.0; 4], 0.0); L];
        for l in 0..L {
            let (y_new, e) = combine(&y[l], h[l], &room[l]);
            out[l] = (y_new, scaled_error(&y[l], &y_new, &e, tol));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x'' = -x` in both positions.
    struct Osc;
    impl Rhs for Osc {
        fn rhs(&self, y: &Vec4) -> Vec4 {
            [y[2], y[3], -y[0], -y[1]]
        }
    }

    #[test]
    fn single_step_is_twelfth_order_in_position_and_velocity() {
        // Local error O(h^13): halving h divides it by about 2^13 = 8192.
        let y0 = [0.0, 1.0, 1.0, 0.0];
        let f0 = Osc.rhs(&y0);
        let err = |h: f64| {
            let y = rkn12_step(&Osc, &y0, &f0, h);
            ((y[0] - h.sin()).abs(), (y[2] - h.cos()).abs())
        };
        let (big, small) = (err(2.0), err(1.0));
        for (a, b) in [(big.0, small.0), (big.1, small.1)] {
            let ratio = a / b;
            assert!(
                ratio > 4000.0 && ratio < 16000.0,
                "ratio {ratio} ({a:e} / {b:e})"
            );
        }
    }

    #[test]
    fn error_estimate_is_that_of_the_tenth_order_solution() {
        // The estimate (12th- minus 10th-order) behaves as h^11: halving h divides it by 2048.
        let y0 = [0.0, 1.0, 1.0, 0.0];
        let f0 = Osc.rhs(&y0);
        let tol = Tolerances {
            rtol: 0.0,
            atol: 1.0,
        };
        let ratio =
            Rkn12::trial(&Osc, &y0, &f0, 1.6, &tol).1 / Rkn12::trial(&Osc, &y0, &f0, 0.8, &tol).1;
        assert!(ratio > 1000.0 && ratio < 4000.0, "ratio {ratio}");
    }
}
