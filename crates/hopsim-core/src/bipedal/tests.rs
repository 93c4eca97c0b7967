use super::*;

/// 80 kg, l0 = 1 m: the model at `k_kn` kN/m and `alpha0_deg` from the horizontal.
fn walker(k_kn: f64, alpha0_deg: f64) -> Biped {
    let k = k_kn * 1000.0 / (80.0 * 9.81);
    Biped::new(LegLaw::default(), k, (90.0 - alpha0_deg).to_radians()).unwrap()
}

#[test]
fn a_walking_step_conserves_energy_and_is_classified() {
    let b = walker(16.0, 69.0);
    let e = 820.0 / (80.0 * 9.81);
    let map = SectionMap {
        biped: b,
        section: Section::Vlo,
        energy: e,
    };
    let (x, s) = map.next([0.975, 0.0]).unwrap();
    assert_eq!(s.gait, Gait::Walking);
    assert!(s.double_support > 0.3 && s.flight == 0.0, "{s:?}");
    assert!(s.energy_drift < 1e-12, "{}", s.energy_drift);
    // Near the symmetric gait at 0.97473: almost back to itself.
    assert!((x[0] - 0.975).abs() < 1e-3 && x[1].abs() < 1e-2, "{x:?}");
}

#[test]
fn lossy_laws_and_bad_parameters_are_refused() {
    use crate::stance::force::DampedLeg;
    let law = LegLaw::Damped(DampedLeg::new(0.1, 0.0).unwrap());
    assert!(matches!(
        Biped::new(law, 20.0, 0.3),
        Err(BipedError::LossyLaw("damped"))
    ));
    assert!(Biped::new(LegLaw::default(), -1.0, 0.3).is_err());
    assert!(Biped::new(LegLaw::default(), 20.0, 1.6).is_err());
}

/// The peaks of each leg's force and of the vertical ground force are located inside the
/// integrator's steps: they agree with the largest of samples taken every 1e-4 (whose own
/// error, the force's curvature times the half interval squared, is below 1e-7 body weights)
/// and are never below them.
#[test]
fn the_force_peaks_are_the_trajectory_s_largest_forces() {
    let b = walker(14.0, 70.0);
    let (h, vx) = (0.978217, 1.1 / 9.81f64.sqrt());
    let run = b.run(Config::at_vlo(h, vx, 0.0), 6, Some(1e-4), 1_000_000);
    assert_eq!(run.end, RunEnd::Completed);
    let samples = &run.trace.as_ref().unwrap().samples;
    for st in &run.steps[1..] {
        let inside: Vec<&BipedSample> = samples
            .iter()
            .filter(|p| p.t >= st.t0 && p.t <= st.t1)
            .collect();
        for (i, want) in [st.peak_force[0], st.peak_force[1], st.peak_vertical_force]
            .into_iter()
            .enumerate()
        {
            let got = inside
                .iter()
                .map(|p| if i < 2 { p.force[i] } else { p.ground[1] })
                .fold(0.0, f64::max);
            assert!(
                want >= got - 1e-12 && want - got < 1e-7,
                "step {} peak {i}: located {want}, sampled {got}",
                st.step
            );
        }
    }
}
