//! The bipedal model's equations of motion in a support phase (the body pulled by each leg on
//! the ground, `F(L_i) / L_i (x - f_i, y)`, and gravity) and the events that can end it, as one
//! event function: the largest of the armed events' functions rises through zero when the
//! first of them does.

use super::Biped;
use crate::integrate::{integrate_to_event, Control, Ending, Event, Rhs, StepView, Vec4};
use crate::model::Failure;
use crate::stance::force::{LawVisitor, LegForce};

/// How far past its exact crossing an event fires that a phase can start at: the body's rise
/// above the landing height that arms the swing leg ([`Landing::Waiting`]), and a leg's
/// extension beyond its rest length that lifts it off. The phase that starts there (after the
/// arming, after a touchdown: the new leg at its rest length, after a flight's touchdown: the
/// body at the landing height) then has that event's function at `-EVENT_MARGIN`, not at
/// zero: the largest of the event functions must start below zero for the rising crossing of
/// another event in the first step (the stance leg's take-off just after the arming, the
/// trailing leg's just after a touchdown) to be seen. A leg 1e-12 beyond its rest length pulls
/// with 1e-12 body weights per unit stiffness: the dynamics do not change.
const EVENT_MARGIN: f64 = 1e-12;

/// The support phase's right-hand side: the legs whose feet are on the ground.
#[derive(Debug, Clone, Copy)]
pub(super) struct Legs<F> {
    pub law: F,
    pub k: f64,
    pub feet: [Option<f64>; 2],
}

impl<F: LegForce> Legs<F> {
    /// The leg `i`'s length and force (body weights) at the state `s`.
    #[inline(always)]
    pub fn length_and_force(&self, i: usize, s: &Vec4) -> Option<(f64, f64)> {
        self.feet[i].map(|f| {
            let l = (s[0] - f).hypot(s[1]);
            (l, self.law.force_at_length(self.k, l))
        })
    }
}

impl<F: LegForce> Rhs for Legs<F> {
    const SECOND_ORDER: bool = true;
    const POSITION_FORCES: bool = true;

    #[inline(always)]
    fn rhs(&self, y: &Vec4) -> Vec4 {
        let (mut ax, mut ay) = (0.0, -1.0);
        for f in self.feet.iter().flatten() {
            let (px, py) = self.law.pull(self.k, y[0] - f, y[1]);
            ax += px;
            ay += py;
        }
        [y[2], y[3], ax, ay]
    }

    #[inline]
    fn step_hint(&self) -> Option<f64> {
        Some(0.3 / (self.law.stiffness_scale(self.k) + 1.0).sqrt())
    }

    #[inline(always)]
    fn jerk(&self, y: &Vec4, _f: &Vec4) -> Option<[f64; 2]> {
        let mut j = [0.0, 0.0];
        for f in self.feet.iter().flatten() {
            let r = self.law.pull_rate(self.k, &[y[0] - f, y[1], y[2], y[3]]);
            j[0] += r[0];
            j[1] += r[1];
        }
        Some(j)
    }
}

/// What ended a phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Trigger {
    /// The swing leg reached the ground.
    Touchdown,
    /// The body rose above the landing height: the swing leg may land on the way down.
    Armed,
    /// Leg `i` regained its rest length.
    TakeOff(usize),
    /// The single-support leg became vertical.
    Vlo,
    /// The body reached the fall height.
    Fall,
    /// The forward speed reversed.
    Backwards,
}

/// When the swing leg of a phase may land.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Landing {
    /// No leg swings.
    None,
    /// It lands when the body falls to this height.
    Armed(f64),
    /// The body is below the landing height (this one): the leg lands once it has risen
    /// above it and falls back.
    Waiting(f64),
}

/// The armed events of a phase.
#[derive(Debug, Clone, Copy)]
pub(super) struct Watch<'a, F> {
    pub legs: &'a Legs<F>,
    /// When the swing leg may land.
    pub landing: Landing,
    /// The single-support foot, when the VLO is ahead.
    pub vlo_foot: Option<f64>,
    pub fall_height: f64,
}

impl<F: LegForce> Watch<'_, F> {
    /// Each armed event's value and rate (given `f = y'`).
    #[inline(always)]
    fn each(&self, y: &Vec4, f: Option<&Vec4>) -> impl Iterator<Item = (Trigger, f64, f64)> {
        let rate = |r: &dyn Fn(&Vec4) -> f64| f.map_or(0.0, r);
        let mut out: [Option<(Trigger, f64, f64)>; 6] = [None; 6];
        match self.landing {
            Landing::Armed(h) => out[0] = Some((Trigger::Touchdown, h - y[1], -y[3])),
            Landing::Waiting(h) => out[0] = Some((Trigger::Armed, y[1] - h - EVENT_MARGIN, y[3])),
            Landing::None => {}
        }
        for i in 0..2 {
            if let Some(foot) = self.legs.feet[i] {
                let (dx, l2) = (y[0] - foot, (y[0] - foot).powi(2) + y[1] * y[1]);
                // (L^2 - 1)/2 rises with L: its rate is L L' = dx x' + y y'.
                out[1 + i] = Some((
                    Trigger::TakeOff(i),
                    0.5 * (l2 - 1.0) - EVENT_MARGIN,
                    dx * y[2] + y[1] * y[3],
                ));
            }
        }
        if let Some(foot) = self.vlo_foot {
            out[3] = Some((Trigger::Vlo, y[0] - foot, y[2]));
        }
        out[4] = Some((Trigger::Fall, self.fall_height - y[1], -y[3]));
        out[5] = Some((Trigger::Backwards, -y[2], rate(&|f| -f[2])));
        out.into_iter().flatten()
    }

    /// The event that is largest at `y` (the one that fired, at an event).
    pub fn largest(&self, y: &Vec4) -> Trigger {
        self.each(y, None)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(Trigger::Fall, |e| e.0)
    }
}

impl<F: LegForce> Event for Watch<'_, F> {
    #[inline(always)]
    fn value(&self, y: &Vec4) -> f64 {
        self.each(y, None)
            .fold(f64::NEG_INFINITY, |m, e| m.max(e.1))
    }

    #[inline(always)]
    fn rate(&self, y: &Vec4, f: &Vec4) -> f64 {
        self.each(y, Some(f))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0.0, |e| e.2)
    }
}

/// The end of a support phase.
#[derive(Debug, Clone)]
pub(super) struct PhaseEnd {
    pub t: f64,
    pub s: Vec4,
    /// The event, or the failure.
    pub result: Result<Trigger, Failure>,
    /// The accepted steps (when asked for), for samples.
    pub steps: Vec<StepView>,
    /// The largest force of each leg and the largest vertical ground force, seen at the
    /// accepted steps.
    pub peaks: [f64; 3],
}

/// What a support phase is asked.
#[derive(Debug, Clone, Copy)]
pub(super) struct PhaseSpec {
    pub t0: f64,
    pub s0: Vec4,
    pub feet: [Option<f64>; 2],
    pub landing: Landing,
    pub vlo_foot: Option<f64>,
    pub record: bool,
}

/// Integrates a support phase to its first event.
pub(super) struct Integrate<'a> {
    pub biped: &'a Biped,
    pub spec: PhaseSpec,
}

impl LawVisitor for Integrate<'_> {
    type Output = PhaseEnd;

    fn visit<F: LegForce>(self, law: F) -> PhaseEnd {
        let b = self.biped;
        let sp = self.spec;
        let legs = Legs {
            law,
            k: b.k,
            feet: sp.feet,
        };
        let watch = Watch {
            legs: &legs,
            landing: sp.landing,
            vlo_foot: sp.vlo_foot,
            fall_height: b.settings.fall_height,
        };
        let mut steps = Vec::new();
        let mut peaks = [0.0f64; 3];
        let mut limit: Option<Failure> = None;
        let out = integrate_to_event(
            &legs,
            &watch,
            sp.t0,
            sp.s0,
            sp.t0 + b.settings.max_phase_time,
            &b.settings.tolerances,
            b.settings.backend,
            |st| {
                let y = &st.y1;
                let mut fy = 0.0;
                for i in 0..2 {
                    if let Some((l, f)) = legs.length_and_force(i, y) {
                        peaks[i] = peaks[i].max(f);
                        fy += f * y[1] / l;
                        if let Some(fail) = law.limit(l * l) {
                            limit = Some(fail);
                        }
                    }
                }
                peaks[2] = peaks[2].max(fy);
                if sp.record {
                    steps.push(*st);
                }
                if limit.is_some() {
                    Control::Abort
                } else {
                    Control::Continue
                }
            },
        );
        let result = match out.ending {
            Ending::Event => Ok(watch.largest(&out.y)),
            Ending::Aborted => Err(limit.unwrap_or(Failure::IntegrationFailed)),
            Ending::TimeLimit => Err(Failure::NoLiftOff),
            Ending::Failed => Err(Failure::IntegrationFailed),
        };
        PhaseEnd {
            t: out.t,
            s: out.y,
            result,
            steps,
            peaks,
        }
    }
}
