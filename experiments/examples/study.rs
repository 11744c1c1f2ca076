//! Runs the `study-observer` study (the full design, or the reduced one with `--reduced`) and
//! writes it into `target/run-all/study-observer/`, printing the generated conclusions.
//!
//! `cargo run --release -p experiments --example study [-- --reduced] [-- --serial]`

fn main() -> Result<(), experiments::ExperimentError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let design = if args.iter().any(|a| a == "--reduced") {
        experiments::study::StudyDesign::reduced(5.0)
    } else {
        experiments::study::StudyDesign::full()
    };
    let parallel = !args.iter().any(|a| a == "--serial");
    let dir = experiments::report::run_all_dir().join("study-observer");
    let start = std::time::Instant::now();
    let (results, _) =
        experiments::study::output::run_and_write(&dir, &design, parallel, true, "")?;
    let analysis = experiments::study::analysis::analyse(&results);
    println!("{}", experiments::study::analysis::conclusions(&analysis));
    println!();
    println!("{}", experiments::study::factor2::conclusions(&results.factor2));
    println!(
        "\n{} runs in {:.1} s, written to {}",
        experiments::study::run_count(&design),
        start.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}
