//! Runs a scenario file and prints its apex heights:
//! `cargo run --example run_scenario -- scenarios/seyfarth2002.toml`.

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "scenarios/seyfarth2002.toml".into());
    let scenario = match hopsim::scenario::Scenario::from_file(path.as_ref()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    println!("{}", scenario.name);
}
