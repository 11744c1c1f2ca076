//! Runs the four LuGre golden experiments of SPEC §2.1 and prints their key numbers.
//!
//! `cargo run --release -p friction-models --example golden_summary`

use friction_models::golden;

fn main() -> Result<(), friction_models::FrictionError> {
    let p = golden::presliding();
    let max_x = p.displacement.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
    let max_v = p.velocity.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
    println!("presliding: peak |x| = {:.2} µm, peak |v| = {max_v:.2e} m/s", max_x * 1e6);

    for l in golden::frictional_lag(&[1.0, 10.0, 25.0])? {
        println!(
            "frictional lag: ω = {:>4} rad/s, loop area ∮F dv = {:.3e} N·m/s",
            l.omega, l.loop_area
        );
    }

    for b in golden::breakaway(&[0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]) {
        match b.breakaway_force {
            Some(f) => println!("break-away: rate {:>5} N/s -> {f:.4} N", b.rate),
            None => println!("break-away: rate {:>5} N/s -> none within the ramp", b.rate),
        }
    }

    let s = golden::stick_slip();
    match s.period {
        Some(t) => println!("stick-slip: period {t:.4} s, slip onsets {:.3?}", s.slip_onsets),
        None => println!("stick-slip: no periodic motion found"),
    }
    Ok(())
}
