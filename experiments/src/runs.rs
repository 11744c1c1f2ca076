//! Running a set of scenarios: each identification once, then every evaluation run (in
//! parallel with rayon when the `parallel` feature is on and asked for), results in the
//! order of the specs.
//!
//! Every scenario is a deterministic function of its spec (the sensor noise is seeded) and
//! of its identification, which is a deterministic function of [`identify::key`]; sharing
//! an identification between the specs with the same key therefore changes no result, and the
//! outputs have the same bytes serially, in parallel and on any thread count.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use crate::error::Result;
use crate::identify::{self, Identification};
use crate::result::ScenarioResult;
use crate::spec::ScenarioSpec;

/// Maps `f` over `items` in order, in parallel when `parallel` (and the `parallel` feature is
/// on).
///
/// # Errors
/// The first error, in `items` order.
pub fn map_ordered<T: Sync, U: Send>(
    items: &[T],
    parallel: bool,
    f: impl Fn(&T) -> Result<U> + Sync + Send,
) -> Result<Vec<U>> {
    #[cfg(feature = "parallel")]
    if parallel {
        return items.par_iter().map(f).collect();
    }
    let _ = parallel;
    items.iter().map(f).collect()
}

/// Runs `specs`; results are in the order of `specs` and identical serially and in
/// parallel.
///
/// # Errors
/// The first scenario error, in `specs` order.
pub fn run_specs(specs: &[ScenarioSpec], parallel: bool) -> Result<Vec<ScenarioResult>> {
    run_specs_with_progress(specs, parallel, &|| {})
}

/// As [`run_specs`], calling `tick` after each scenario (for a progress bar).
///
/// # Errors
/// As [`run_specs`].
pub fn run_specs_with_progress(
    specs: &[ScenarioSpec],
    parallel: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<ScenarioResult>> {
    // Stage 2 once per key, in first-appearance order.
    let keys: Vec<Option<String>> = specs.iter().map(identify::key).collect::<Result<_>>()?;
    let mut unique: Vec<(&String, &ScenarioSpec)> = Vec::new();
    for (k, s) in keys.iter().zip(specs) {
        if let Some(k) = k {
            if !unique.iter().any(|(u, _)| *u == k) {
                unique.push((k, s));
            }
        }
    }
    let found: Vec<Option<Identification>> =
        map_ordered(&unique, parallel, |(_, s)| identify::identify(s))?;
    let jobs: Vec<(&ScenarioSpec, Option<Identification>)> = specs
        .iter()
        .zip(&keys)
        .map(|(s, k)| {
            let id = k.as_ref().and_then(|k| {
                unique
                    .iter()
                    .position(|(u, _)| *u == k)
                    .and_then(|i| found.get(i).cloned().flatten())
            });
            (s, id)
        })
        .collect();
    map_ordered(&jobs, parallel, |(s, id)| {
        let r = crate::scenario::run_identified(s, id.clone());
        tick();
        r
    })
}
