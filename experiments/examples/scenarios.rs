//! Runs every registered scenario (or the ids given as arguments) and prints `J`.
//!
//! `cargo run --release -p experiments --example scenarios -- sim-dahl-pos lab-none-pos`

fn main() -> Result<(), experiments::ExperimentError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let specs = if args.is_empty() {
        experiments::registry::all()
    } else {
        args.iter().map(|id| experiments::registry::find(id)).collect::<Result<_, _>>()?
    };
    for spec in specs {
        let r = experiments::scenario::run(&spec)?;
        let s = &r.summary;
        println!(
            "{:<24} {:>10} {:>8.3}s {:?} {:?} {:?}",
            s.id,
            s.j.map_or_else(|| "-".to_owned(), |j| format!("{j:.4}")),
            s.wall_time_s,
            s.diverged_at,
            s.reason,
            s.identified
        );
    }
    Ok(())
}
