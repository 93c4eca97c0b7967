//! Runs a scenario file and prints the apex of every step:
//! `cargo run --example run_scenario -- scenarios/seyfarth2002.toml`.

use hopsim::scenario::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("scenarios/seyfarth2002.toml".into());
    let scenario = Scenario::from_file(path.as_ref())?;
    let out = hopsim::setting::simulate(scenario, None)?;
    let s = &out.summary;
    println!(
        "{}: {} dynamics, k = {:.2} kN/m",
        s.scenario, s.dynamics, s.k_kn_per_m
    );
    for step in &s.steps {
        println!(
            "step {:>3}: apex {:.6} m at {:.4} m/s",
            step.step, step.apex_height_m, step.apex_speed_m_s
        );
    }
    println!("outcome: {}", s.outcome);
    Ok(())
}
