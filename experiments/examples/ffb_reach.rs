//! Can any member of the lab family give the thesis's friction feedback at all? The one `J`
//! every calibration misses is friction feedback's (+30 … +57 % over the stored and the
//! identification-share calibrations' best members of either velocity source). This probe drops every
//! other piece of evidence and asks the family only for the three model-free methods, which
//! need no identification: no compensation (1.255), PI (0.697) and friction feedback
//! (0.512), mean `J` over the calibration's four seeds.
//!
//! 1. A seeded scan of `N` random members (unit cube, both velocity sources) scores
//!    `Σ (ln(J/J_thesis)/0.05)²` over the three, and prints the spread of the two ratios
//!    that friction feedback's number fixes, `J_ffb/J_none` (thesis 0.408) and
//!    `J_ffb/J_PI` (0.735), over the members whose runs all stay up.
//! 2. A local scan: 30 seeded random members within ±0.2 (unit coordinates) of each start
//!    below, the velocity source kept, with the same two ratios.
//! 3. Nelder–Mead (argmin) on the same three-item cost, each within its start's velocity
//!    source, from the stored calibration's best member and its best analog member, today's
//!    lab, the calibration's fixed start points (`family::START_POINTS`) and the best scan
//!    point of each velocity source.
//!
//! `cargo run --release -p experiments --features parallel --example ffb_reach [N] [budget]`
//! (defaults 400, 300)

use std::sync::Mutex;

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use experiments::calibration::evidence::mean_se;
use experiments::calibration::{branch_simplex, member_specs};
use experiments::lab::family::{ANALOG_VELOCITY, DIM, Member, START_POINTS, TODAY};
use experiments::runs::map_ordered;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SEEDS: [u64; 4] = [0, 1, 2, 3];
/// Thesis `J` of no compensation, PI and friction feedback.
const THESIS: [f64; 3] = [1.255, 0.697, 0.512];
/// Half-width of the local scan around each start, in unit coordinates.
const LOCAL: f64 = 0.2;
/// Local-scan members per start.
const LOCAL_PER_START: usize = 30;
/// Indices of those three in `member_specs`.
const SPECS: [usize; 3] = [0, 2, 3];

/// Mean `J` of the three methods over [`SEEDS`] and its standard error (`NaN` if a run fell),
/// the seeds in parallel with the `parallel` feature.
fn three_j(member: &Member) -> ([f64; 3], [f64; 3]) {
    let per_seed = |seed: u64| -> [f64; 3] {
        let k = experiments::lab::calibrated::OBSERVER_GAIN; // unused: no observer is run
        let Ok(specs) = member_specs(member, seed, 20.0, k) else { return [f64::NAN; 3] };
        SPECS.map(|i| {
            experiments::scenario::run(&specs[i]).ok().and_then(|r| r.summary.j).unwrap_or(f64::NAN)
        })
    };
    // `per_seed` cannot fail (a failed run is a NaN), so the map is always `Ok`.
    let rows =
        map_ordered(&SEEDS, cfg!(feature = "parallel"), |&s| Ok(per_seed(s))).unwrap_or_default();
    let (mut mean, mut se) = ([f64::NAN; 3], [f64::NAN; 3]);
    for m in 0..3 {
        let js: Vec<f64> = rows.iter().map(|r| r[m]).collect();
        if js.len() == SEEDS.len() && js.iter().all(|j| j.is_finite()) {
            (mean[m], se[m]) = mean_se(&js).unwrap_or((f64::NAN, f64::NAN));
        }
    }
    (mean, se)
}

fn cost(j: &[f64; 3]) -> f64 {
    let c: f64 = j.iter().zip(THESIS).map(|(j, t)| ((j / t).ln() / 0.05).powi(2)).sum();
    if c.is_finite() { c } else { 1e4 }
}

/// One evaluation: the member, its mean `J` and their standard errors, its cost.
type Logged = (Member, [f64; 3], [f64; 3], f64);

struct Three {
    log: Mutex<Vec<Logged>>,
}

impl CostFunction for Three {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Self::Param) -> Result<f64, argmin::core::Error> {
        let outside: f64 = u.iter().map(|x| (x - x.clamp(0.0, 1.0)).powi(2)).sum();
        let m = Member::from_unit(u);
        let (j, se) = three_j(&m);
        let c = cost(&j) + 1e3 * outside;
        if let Ok(mut log) = self.log.lock() {
            log.push((m, j, se, c));
        }
        Ok(c)
    }
}

/// One member's line: each mean `J` ± its standard error over the seeds with its deviation
/// from the thesis, and the two ratios of the means.
fn show(label: &str, m: &Member, j: &[f64; 3], se: &[f64; 3], c: f64) {
    println!(
        "{label:<28} cost {c:>8.2}  none {:.3} ± {:.3} ({:+.0} %)  PI {:.3} ± {:.3} ({:+.0} %)  ffb {:.3} ± {:.3} ({:+.0} %)  ffb/none {:.3}  ffb/PI {:.3}  analog {}",
        j[0],
        se[0],
        100.0 * (j[0] / THESIS[0] - 1.0),
        j[1],
        se[1],
        100.0 * (j[1] / THESIS[1] - 1.0),
        j[2],
        se[2],
        100.0 * (j[2] / THESIS[2] - 1.0),
        j[2] / j[0],
        j[2] / j[1],
        m.analog_velocity()
    );
}

fn quantiles(mut v: Vec<f64>) -> String {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return "none".into();
    }
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    format!("min {:.3}, 10 % {:.3}, median {:.3} (of {})", q(0.0), q(0.1), q(0.5), v.len())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let specs = member_specs(&Member(TODAY), 0, 20.0, 1.0)?;
    for (i, stem) in SPECS.iter().zip(["lab-none-pos", "lab-pi-pos", "lab-ffb-pos"]) {
        if specs[*i].id != stem {
            return Err(format!("member_specs[{i}] is {}, not {stem}", specs[*i].id).into());
        }
    }
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(Ok(400), |s| s.parse())?;
    let budget: usize = args.next().map_or(Ok(300), |s| s.parse())?;
    let mut rng = ChaCha8Rng::seed_from_u64(2004);
    let mut scan = Vec::with_capacity(n);
    for _ in 0..n {
        let u: Vec<f64> = (0..DIM).map(|_| rng.random::<f64>()).collect();
        let m = Member::from_unit(&u);
        let (j, _) = three_j(&m);
        scan.push((m, j, cost(&j)));
    }
    let up: Vec<&(Member, [f64; 3], f64)> =
        scan.iter().filter(|(_, j, _)| j.iter().all(|x| x.is_finite())).collect();
    println!("scan: {n} random members, {} with every run up", up.len());
    println!("  ffb/none: {}", quantiles(up.iter().map(|(_, j, _)| j[2] / j[0]).collect()));
    println!("  ffb/PI:   {}", quantiles(up.iter().map(|(_, j, _)| j[2] / j[1]).collect()));
    let banded: Vec<_> =
        up.iter().filter(|(_, j, _)| (j[0] / THESIS[0] - 1.0).abs() <= 0.2).collect();
    println!(
        "  with none within 20 %: {}; ffb/none there: {}",
        banded.len(),
        quantiles(banded.iter().map(|(_, j, _)| j[2] / j[0]).collect())
    );
    let stored = experiments::calibration::parse(&std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lab-calibration.json"),
    )?)?;
    let mut starts = vec![("calibrated member", stored.best), ("today's lab", Member(TODAY))];
    for b in &stored.branches {
        if b.member.analog_velocity() {
            starts.push(("stored best analog member", b.member));
        }
    }
    let names =
        ["family v1 best", "explored", "v2 best at 40", "v2 best", "v2 best, analog", "v3 best"];
    for (name, p) in names.into_iter().zip(START_POINTS) {
        // The stored best may be a fixed start point (version 3's best is): once is enough.
        if starts.iter().all(|(_, m)| *m != Member(p)) {
            starts.push((name, Member(p)));
        }
    }
    for analog in [false, true] {
        if let Some((m, _, _)) = scan
            .iter()
            .filter(|(m, _, _)| m.analog_velocity() == analog)
            .min_by(|a, b| a.2.total_cmp(&b.2))
        {
            starts.push((
                if analog { "best scan point, analog" } else { "best scan point, encoder" },
                *m,
            ));
        }
    }
    // 2. A local scan: random members near each start (each unit coordinate moved by up to
    // ±LOCAL, the velocity source kept), where the runs mostly stay up.
    let mut local = Vec::new();
    for (_, start) in &starts {
        let u0 = start.to_unit();
        for _ in 0..LOCAL_PER_START {
            let u: Vec<f64> = u0
                .iter()
                .enumerate()
                .map(|(i, x)| {
                    if i == ANALOG_VELOCITY {
                        *x
                    } else {
                        x + LOCAL * (2.0 * rng.random::<f64>() - 1.0)
                    }
                })
                .collect();
            let m = Member::from_unit(&u);
            let (j, se) = three_j(&m);
            if j.iter().all(|x| x.is_finite()) {
                local.push((m, j, se));
            }
        }
    }
    println!(
        "local scan: {} members within ±{LOCAL} of the {} starts, {} with every run up",
        LOCAL_PER_START * starts.len(),
        starts.len(),
        local.len()
    );
    println!("  ffb/none: {}", quantiles(local.iter().map(|(_, j, _)| j[2] / j[0]).collect()));
    println!("  ffb/PI:   {}", quantiles(local.iter().map(|(_, j, _)| j[2] / j[1]).collect()));
    let near: Vec<f64> = local
        .iter()
        .filter(|(_, j, _)| j[..2].iter().zip(THESIS).all(|(j, t)| (j / t - 1.0).abs() <= 0.2))
        .map(|(_, j, _)| j[2] / j[1])
        .collect();
    println!("  ffb/PI with none and PI within 20 %: {}", quantiles(near));
    let ratio = |j: &[f64; 3]| j[2] / j[1];
    if let Some((m, j, se)) = local.iter().min_by(|a, b| ratio(&a.1).total_cmp(&ratio(&b.1))) {
        show("  its lowest ffb/PI", m, j, se, cost(j));
        println!("  that member: {:?}", m.0);
    }
    // 3. Nelder–Mead from each start.
    for (label, start) in starts {
        let (j0, se0) = three_j(&start);
        show(&format!("{label} (start)"), &start, &j0, &se0, cost(&j0));
        let u0 = start.to_unit();
        let simplex = branch_simplex(&u0);
        let problem = Three { log: Mutex::new(Vec::new()) };
        let solver: NelderMead<Vec<f64>, f64> = NelderMead::new(simplex).with_sd_tolerance(1e-9)?;
        let iters = budget.saturating_sub(DIM + 1).div_ceil(2).max(1) as u64;
        let res = Executor::new(problem, solver).configure(|s| s.max_iters(iters)).run()?;
        let log =
            res.problem.problem.map(|p| p.log.into_inner().unwrap_or_default()).unwrap_or_default();
        if let Some((m, j, se, c)) = log.iter().min_by(|a, b| a.3.total_cmp(&b.3)) {
            show(&format!("{label} → refined ({} evals)", log.len()), m, j, se, *c);
        }
    }
    Ok(())
}
