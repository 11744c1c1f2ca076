//! Running a set of scenarios: each identification once, then every evaluation run (in
//! parallel with rayon when the `parallel` feature is on and asked for), results in the
//! order of the specs.
//!
//! Every scenario is a deterministic function of its spec (the sensor noise is seeded) and
//! of its identification, which is a deterministic function of [`identify::key`]; sharing
//! an identification between the specs with the same key therefore changes no result, and the
//! outputs have the same bytes serially, in parallel and on any thread count.
//!
//! The same argument lets a run set compute each distinct scenario once: [`RunCache`] keys
//! what a set of sections reads from a run by [`spec_hash`] (the spec without its id and
//! description), so that sections which run the same scenario under different ids share it.
//! It lives as long as the run set that creates it (no global cache).

use std::collections::HashMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

#[cfg(feature = "parallel")]
use rayon::prelude::*;
use sha2::{Digest, Sha256};

use crate::error::Result;
use crate::identify::{self, Identification, TraceSink};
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
/// parallel. A scenario that cannot be run (an error, not a divergence) becomes a result
/// with status `failed` and the error as its reason; the others still run.
///
/// # Errors
/// Invalid or repeated ids ([`crate::spec::check_ids`]), checked before anything runs.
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
    run_set(specs, parallel, tick, &TraceSink::memory())
}

/// As [`run_specs_with_progress`], streaming every trace to `ID.csv` and
/// `ID-identification.csv` in `dir` as the runs go (memory independent of the horizons);
/// the results hold thinned copies for figures.
///
/// # Errors
/// As [`run_specs`].
pub fn run_specs_into(
    specs: &[ScenarioSpec],
    parallel: bool,
    tick: &(dyn Fn() + Sync),
    dir: &std::path::Path,
) -> Result<Vec<ScenarioResult>> {
    run_set(specs, parallel, tick, &TraceSink::files(dir))
}

/// As [`run_specs`], the traces going to `sink` (in memory or streamed to a folder) and
/// every closed-loop run adding its samples to the sink's counter as it goes (progress
/// inside a long run; it reaches [`sample_total`] when every run completes); `tick` is
/// called after each scenario. The results do not depend on the counting.
///
/// # Errors
/// As [`run_specs`].
pub fn run_specs_to(
    specs: &[ScenarioSpec],
    parallel: bool,
    tick: &(dyn Fn() + Sync),
    sink: &TraceSink<'_>,
) -> Result<Vec<ScenarioResult>> {
    run_set(specs, parallel, tick, sink)
}

/// The closed-loop samples a run set of `specs` simulates when nothing stops early: each
/// identification run once per [`identify::key`] (the staged LuGre identification is not a
/// closed-loop run and counts 0), and every evaluation run. A spec whose samples cannot be
/// formed (an invalid horizon) counts 0.
pub fn sample_total(specs: &[ScenarioSpec]) -> u64 {
    let samples = |s: &ScenarioSpec, horizon: f64| {
        crate::build::settings(s, horizon).samples().map_or(0, |n| n as u64)
    };
    let mut keys: Vec<String> = Vec::new();
    let mut total = 0;
    for s in specs {
        total += samples(s, s.horizon);
        match identify::needed(s) {
            None | Some(identify::IdentificationKind::LuGre) => {}
            Some(_) => match identify::key(s).ok().flatten() {
                Some(k) if keys.contains(&k) => {}
                Some(k) => {
                    keys.push(k);
                    total += samples(s, s.identification_horizon);
                }
                None => total += samples(s, s.identification_horizon),
            },
        }
    }
    total
}

/// An identification, or why it failed (shared by every spec with its key).
type Found = std::result::Result<Option<Identification>, String>;

fn run_set(
    specs: &[ScenarioSpec],
    parallel: bool,
    tick: &(dyn Fn() + Sync),
    sink: &TraceSink<'_>,
) -> Result<Vec<ScenarioResult>> {
    crate::spec::check_ids(specs.iter().map(|s| s.id.as_str()))?;
    // Stage 2 once per key, in first-appearance order; a spec whose key cannot be formed
    // gets its own identification (and fails there if it must).
    let keys: Vec<Option<String>> = specs.iter().map(|s| identify::key(s).ok().flatten()).collect();
    let mut unique: Vec<(&String, &ScenarioSpec)> = Vec::new();
    for (k, s) in keys.iter().zip(specs) {
        if let Some(k) = k {
            if !unique.iter().any(|(u, _)| *u == k) {
                unique.push((k, s));
            }
        }
    }
    let found: Vec<Found> = map_ordered(&unique, parallel, |(_, s)| {
        Ok(identify::identify_to(s, sink).map_err(|e| e.to_string()))
    })?;
    let jobs: Vec<(&ScenarioSpec, Option<&Found>)> = specs
        .iter()
        .zip(&keys)
        .map(|(s, k)| {
            let id = k
                .as_ref()
                .and_then(|k| unique.iter().position(|(u, _)| *u == k).and_then(|i| found.get(i)));
            (s, id)
        })
        .collect();
    map_ordered(&jobs, parallel, |(s, id)| {
        let r = match id {
            Some(Ok(identification)) => crate::scenario::run_to(s, identification.clone(), sink),
            Some(Err(reason)) => Err(crate::ExperimentError::Identification {
                id: s.id.clone(),
                reason: reason.clone(),
            }),
            None => {
                identify::identify_to(s, sink).and_then(|i| crate::scenario::run_to(s, i, sink))
            }
        };
        tick();
        Ok(r.unwrap_or_else(|e| ScenarioResult::failed(s, &e)))
    })
}

/// The SHA-256 of `spec`'s JSON with its id and description cleared: everything a run's
/// numbers depend on (the sensor seed included), and nothing they do not.
///
/// # Errors
/// [`crate::ExperimentError::Serialise`] if the spec cannot be written as JSON.
pub fn spec_hash(spec: &ScenarioSpec) -> Result<[u8; 32]> {
    let mut s = spec.clone();
    s.id.clear();
    s.description.clear();
    let text = serde_json::to_string(&s).map_err(|e| crate::ExperimentError::Serialise {
        what: "scenario spec hash",
        reason: e.to_string(),
    })?;
    Ok(Sha256::digest(text.as_bytes()).into())
}

/// What a run set has computed, by [`spec_hash`]: `T` is what its readers keep of a run (a
/// `J`, a summary, trace statistics), computed once per distinct spec however many sections
/// ask for it. Errors are not kept (a later reader computes the same error again); two
/// threads asking for a new spec at the same time may both compute it, and both get the same
/// value (runs are deterministic functions of the spec's hash).
///
/// ```
/// use experiments::registry;
/// use experiments::runs::RunCache;
///
/// let cache = RunCache::new();
/// let mut a = registry::find("sim-nofric-pos")?;
/// a.horizon = 1.0;
/// let mut b = a.clone();
/// b.id = "the-same-run".into();
/// let j_a = cache.get_or_run(&a, |r| r.summary.j)?;
/// let j_b = cache.get_or_run(&b, |r| r.summary.j)?;
/// assert_eq!(j_a, j_b);
/// assert_eq!((cache.len(), cache.hits()), (1, 1));
/// // Another seed is another run (here with the same J: this plant has no noise).
/// let mut c = a.clone();
/// c.seed = 7;
/// assert_eq!(cache.get_or_run(&c, |r| r.summary.j)?, j_a);
/// assert_eq!((cache.len(), cache.hits()), (2, 1));
/// # Ok::<(), experiments::ExperimentError>(())
/// ```
#[derive(Debug)]
pub struct RunCache<T> {
    entries: Mutex<HashMap<[u8; 32], T>>,
    hits: AtomicU64,
}

impl<T> Default for RunCache<T> {
    fn default() -> Self {
        Self { entries: Mutex::new(HashMap::new()), hits: AtomicU64::new(0) }
    }
}

impl<T: Clone> RunCache<T> {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// `keep` of the run of `spec` ([`crate::scenario::run`]), computed only if no spec with
    /// the same [`spec_hash`] was run through this cache before.
    ///
    /// # Errors
    /// The run's error, or a spec that cannot be hashed.
    pub fn get_or_run(
        &self,
        spec: &ScenarioSpec,
        keep: impl FnOnce(&ScenarioResult) -> T,
    ) -> Result<T> {
        self.get_or_compute(spec, || crate::scenario::run(spec).map(|r| keep(&r)))
    }

    /// As [`RunCache::get_or_run`] with the value computed by `compute`, which must be a
    /// deterministic function of the spec without its id and description (a run with an
    /// observer alongside, a passive run, …).
    ///
    /// # Errors
    /// As [`RunCache::get_or_run`].
    pub fn get_or_compute(
        &self,
        spec: &ScenarioSpec,
        compute: impl FnOnce() -> Result<T>,
    ) -> Result<T> {
        let key = spec_hash(spec)?;
        if let Some(v) = self.lock().get(&key) {
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(v.clone());
        }
        // Computed outside the lock: other specs run meanwhile.
        let v = compute()?;
        Ok(self.lock().entry(key).or_insert(v).clone())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<[u8; 32], T>> {
        // A panic while holding the lock leaves the map consistent (insertions are whole).
        self.entries.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Distinct specs computed.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether nothing was computed yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Requests answered from the cache.
    pub fn hits(&self) -> u64 {
        self.hits.load(Ordering::Relaxed)
    }
}
