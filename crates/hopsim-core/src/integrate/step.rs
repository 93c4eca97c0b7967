//! One Dormand–Prince 8(5,3) step: the twelve stages, the 8th-order solution, DOP853's
//! combined 5th/3rd-order error estimate, and Hairer's first step size, all written out for a
//! state of fixed dimension `N` (4, the body's, in most uses) so that no step allocates.

use super::dop853_tableau as tab;
use super::method::{Dop853, LaneMethod, Method, Stepper};
use super::{Rhs, Tolerances, Vec4};

/// `y + h k`.
#[inline(always)]
pub(super) fn axpy<const N: usize>(y: &[f64; N], h: f64, k: &[f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for d in 0..N {
        out[d] = y[d] + h * k[d];
    }
    out
}

/// `y + h * sum(c_j k_j)` over the listed stages, written out so that the coefficients are
/// constants in the generated code. The newest stage `$last` is added last, on its own
/// (`(y + h sum_earlier) + (h c_last) k_last`): what the stage waits for is one product and
/// one sum, the rest is computed while the newest stage is.
macro_rules! lin {
    ($n:expr; $y:expr, $h:expr, $k:expr, $s:literal; $($j:literal),* ; $last:literal) => {{
        let mut out = [0.0; $n];
        let h_last = $h * tab::A[$s][$last];
        for d in 0..$n {
            #[allow(unused_mut)]
            let mut acc = 0.0;
            $( acc += tab::A[$s][$j] * $k[$j][d]; )*
            out[d] = ($y[d] + $h * acc) + h_last * $k[$last][d];
        }
        out
    }};
}

/// The twelve stages of one step of size `h` from `y0` with `f0 = f(y0)` (11 evaluations).
#[inline(always)]
fn stages<S: Rhs<N> + ?Sized, const N: usize>(
    sys: &S,
    y0: &[f64; N],
    f0: &[f64; N],
    h: f64,
) -> [[f64; N]; 12] {
    let mut k = [[0.0; N]; 12];
    k[0] = *f0;
    k[1] = sys.rhs(&lin!(N; y0, h, k, 1; ; 0));
    k[2] = sys.rhs(&lin!(N; y0, h, k, 2; 0; 1));
    k[3] = sys.rhs(&lin!(N; y0, h, k, 3; 0; 2));
    k[4] = sys.rhs(&lin!(N; y0, h, k, 4; 0, 2; 3));
    k[5] = sys.rhs(&lin!(N; y0, h, k, 5; 0, 3; 4));
    k[6] = sys.rhs(&lin!(N; y0, h, k, 6; 0, 3, 4; 5));
    k[7] = sys.rhs(&lin!(N; y0, h, k, 7; 0, 3, 4, 5; 6));
    k[8] = sys.rhs(&lin!(N; y0, h, k, 8; 0, 3, 4, 5, 6; 7));
    k[9] = sys.rhs(&lin!(N; y0, h, k, 9; 0, 3, 4, 5, 6, 7; 8));
    k[10] = sys.rhs(&lin!(N; y0, h, k, 10; 0, 3, 4, 5, 6, 7, 8; 9));
    k[11] = sys.rhs(&lin!(N; y0, h, k, 11; 0, 3, 4, 5, 6, 7, 8, 9; 10));
    k
}

/// The 8th-order increment `sum(b_i k_i)`.
#[inline(always)]
fn combine<const N: usize>(k: &[[f64; N]; 12]) -> [f64; N] {
    let mut s = [0.0; N];
    for d in 0..N {
        s[d] = tab::B[0] * k[0][d]
            + tab::B[5] * k[5][d]
            + tab::B[6] * k[6][d]
            + tab::B[7] * k[7][d]
            + tab::B[8] * k[8][d]
            + tab::B[9] * k[9][d]
            + tab::B[10] * k[10][d]
            + tab::B[11] * k[11][d];
    }
    s
}

/// The two error estimates of DOP853 (5th- and 3rd-order), per component.
#[inline(always)]
fn error_terms<const N: usize>(k: &[[f64; N]; 12], bsum: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut e5 = [0.0; N];
    let mut e3 = [0.0; N];
    for d in 0..N {
        e5[d] = tab::E[0] * k[0][d]
            + tab::E[5] * k[5][d]
            + tab::E[6] * k[6][d]
            + tab::E[7] * k[7][d]
            + tab::E[8] * k[8][d]
            + tab::E[9] * k[9][d]
            + tab::E[10] * k[10][d]
            + tab::E[11] * k[11][d];
        e3[d] = bsum[d] - tab::BHH[0] * k[0][d] - tab::BHH[1] * k[8][d] - tab::BHH[2] * k[11][d];
    }
    (e5, e3)
}

/// The error scale `atol + size * rtol` of a component of magnitude `size`.
#[inline(always)]
pub(super) fn scale(tol: &Tolerances, size: f64) -> f64 {
    tol.atol + size * tol.rtol
}

/// DOP853's scaled error of a step of size `h` from `y` to `y_new` (as in ode_solvers): the
/// 5th-order estimate, damped by the 3rd-order one; the step is acceptable when it is <= 1.
#[inline(always)]
fn scaled_error<const N: usize>(
    y: &[f64; N],
    y_new: &[f64; N],
    (e5, e3): ([f64; N], [f64; N]),
    h: f64,
    tol: &Tolerances,
) -> f64 {
    let (mut err, mut err2) = (0.0, 0.0);
    for i in 0..N {
        let sc = scale(tol, y[i].abs().max(y_new[i].abs()));
        err += (e5[i] / sc).powi(2);
        err2 += (e3[i] / sc).powi(2);
    }
    let mut deno = err + 0.01 * err2;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * err * (1.0 / (deno * N as f64)).sqrt()
}

/// The twelve stages of `L` independent steps at once (lane `l`: system `sys[l]`, size `h[l]`
/// from `y0[l]` with `f0[l] = f(y0[l])`), written into `k`: each stage of every lane before
/// the next stage, so that the lanes' dependent chains of evaluations overlap in the
/// processor. Every lane does exactly the arithmetic of [`stages`], so its result is the same
/// to the bit. (`k` is the caller's, reused from step to step: each stage is written before it
/// is read, and clearing 1.5 kB per step cost 3 % of a sweep.)
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn stages_lanes<S: Rhs, const L: usize>(
    sys: &[S; L],
    y0: &[Vec4; L],
    f0: &[Vec4; L],
    h: &[f64; L],
    k: &mut LaneStages<L>,
) {
    for l in 0..L {
        k[l][0] = f0[l];
    }
    macro_rules! stage {
        ($s:literal; $($j:literal),* ; $last:literal) => {
            for l in 0..L {
                k[l][$s] = sys[l].rhs(&lin!(4; y0[l], h[l], k[l], $s; $($j),* ; $last));
            }
        };
    }
    stage!(1; ; 0);
    stage!(2; 0; 1);
    stage!(3; 0; 2);
    stage!(4; 0, 2; 3);
    stage!(5; 0, 3; 4);
    stage!(6; 0, 3, 4; 5);
    stage!(7; 0, 3, 4, 5; 6);
    stage!(8; 0, 3, 4, 5, 6; 7);
    stage!(9; 0, 3, 4, 5, 6, 7; 8);
    stage!(10; 0, 3, 4, 5, 6, 7, 8; 9);
    stage!(11; 0, 3, 4, 5, 6, 7, 8, 9; 10);
}

/// Room for the stages of `L` lanes' steps (17, the most of any method), reused from step to
/// step.
pub(super) type LaneStages<const L: usize> = [[Vec4; 17]; L];

/// One Dormand–Prince 8th-order step of size `h` (no error estimate): 11 evaluations.
pub fn dop853_step<S: Rhs<N> + ?Sized, const N: usize>(
    sys: &S,
    y0: &[f64; N],
    f0: &[f64; N],
    h: f64,
) -> [f64; N] {
    let k = stages(sys, y0, f0, h);
    axpy(y0, h, &combine(&k))
}

impl Method for Dop853 {
    const TRIAL_EVALUATIONS: u32 = 11;
    const HINT_SCALE: f64 = 1.0;
    const JERK_FINISH: bool = false;

    /// `err^(1/8)` by three square roots (as ode_solvers' controller for beta = 0, without
    /// `powf`).
    #[inline(always)]
    fn error_root(err: f64) -> f64 {
        err.sqrt().sqrt().sqrt()
    }
}

impl<const N: usize> Stepper<N> for Dop853 {
    /// One step of size `h` with its error estimate: the new state and the scaled error
    /// (11 evaluations).
    #[inline(always)]
    fn trial<S: Rhs<N> + ?Sized>(
        sys: &S,
        y: &[f64; N],
        f: &[f64; N],
        h: f64,
        tol: &Tolerances,
    ) -> ([f64; N], f64) {
        let k = stages(sys, y, f, h);
        let bsum = combine(&k);
        let y_new = axpy(y, h, &bsum);
        let err = scaled_error(y, &y_new, error_terms(&k, &bsum), h, tol);
        (y_new, err)
    }

    #[inline(always)]
    fn step<S: Rhs<N> + ?Sized>(sys: &S, y: &[f64; N], f: &[f64; N], h: f64) -> [f64; N] {
        dop853_step(sys, y, f, h)
    }
}

impl LaneMethod for Dop853 {
    /// The trials of `L` independent steps at once (see [`stages_lanes`]), with `room` for
    /// the stages: each lane's new state and scaled error, equal to the bit to those of
    /// [`trial`](Self::trial).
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
        stages_lanes(sys, y, f, h, room);
        let mut out = [([0.0; 4], 0.0); L];
        for l in 0..L {
            let k: &[Vec4; 12] = (&room[l][..12]).try_into().expect("12 stages");
            let bsum = combine(k);
            let y_new = axpy(&y[l], h[l], &bsum);
            let err = scaled_error(&y[l], &y_new, error_terms(k, &bsum), h[l], tol);
            out[l] = (y_new, err);
        }
        out
    }
}

/// Hairer's initial step-size guess (as in ode_solvers' `hinit`): 1 evaluation.
pub(super) fn initial_step<S: Rhs<N> + ?Sized, const N: usize>(
    sys: &S,
    y: &[f64; N],
    f0: &[f64; N],
    tol: &Tolerances,
    h_max: f64,
) -> f64 {
    let (mut d0, mut d1) = (0.0, 0.0);
    for i in 0..N {
        let sc = scale(tol, y[i].abs());
        d0 += (y[i] / sc).powi(2);
        d1 += (f0[i] / sc).powi(2);
    }
    let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * (d0 / d1).sqrt()
    };
    h0 = h0.min(h_max);
    let f1 = sys.rhs(&axpy(y, h0, f0));
    let mut d2 = 0.0;
    for i in 0..N {
        d2 += ((f1[i] - f0[i]) / scale(tol, y[i].abs())).powi(2);
    }
    d2 = d2.sqrt() / h0;
    let h1 = if d1.sqrt().max(d2.abs()) <= 1e-15 {
        1e-6_f64.max(h0 * 1e-3)
    } else {
        (0.01 / d1.sqrt().max(d2)).powf(0.125)
    };
    (100.0 * h0).min(h1.min(h_max))
}
