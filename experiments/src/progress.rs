//! Progress on stderr for long runs: an `indicatif` bar with the `cli` feature, nothing
//! without it (a library user gets no terminal output).
//!
//! Inside one run, the closed loop reports the samples it has done to its recorder
//! ([`crate::sim::Recorder::progress`], every [`crate::sim::PROGRESS_EVERY`] samples); a
//! trace recorder given a [`SampleCounter`] adds them to it. The counter is one shared
//! atomic (and an optional listener, e.g. a progress bar), so counting costs one atomic
//! add per few thousand samples and changes no result.

use std::sync::Arc;
#[cfg(feature = "cli")]
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
#[cfg(feature = "cli")]
use std::time::{Duration, Instant};

/// What is told of every addition to a [`SampleCounter`]: `(added, total so far)`.
type Listener = dyn Fn(u64, u64) + Send + Sync;

#[derive(Default)]
struct CounterInner {
    done: AtomicU64,
    listener: Option<Box<Listener>>,
}

/// A shared count of simulated samples (cheap to clone: all clones count together).
///
/// ```
/// use experiments::progress::SampleCounter;
///
/// let counter = SampleCounter::new();
/// let other = counter.clone();
/// other.add(4096);
/// assert_eq!(counter.get(), 4096);
/// ```
#[derive(Clone, Default)]
pub struct SampleCounter {
    inner: Arc<CounterInner>,
}

impl std::fmt::Debug for SampleCounter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SampleCounter")
            .field("done", &self.get())
            .field("listener", &self.inner.listener.is_some())
            .finish()
    }
}

impl SampleCounter {
    /// A counter at 0 without a listener.
    pub fn new() -> Self {
        Self::default()
    }

    /// A counter at 0 that calls `listener(added, total)` after every addition (from the
    /// thread that adds; keep it cheap).
    pub fn with_listener(listener: impl Fn(u64, u64) + Send + Sync + 'static) -> Self {
        Self {
            inner: Arc::new(CounterInner {
                done: AtomicU64::new(0),
                listener: Some(Box::new(listener)),
            }),
        }
    }

    /// Adds `samples`.
    pub fn add(&self, samples: u64) {
        let total = self.inner.done.fetch_add(samples, Ordering::Relaxed) + samples;
        if let Some(l) = &self.inner.listener {
            l(samples, total);
        }
    }

    /// The samples counted so far.
    pub fn get(&self) -> u64 {
        self.inner.done.load(Ordering::Relaxed)
    }
}

/// A progress counter over `len` steps.
#[derive(Debug)]
pub struct Progress {
    #[cfg(feature = "cli")]
    bar: indicatif::ProgressBar,
}

impl Progress {
    /// A counter over `len` steps labelled `what`, shown on stderr only when `visible` (and
    /// the `cli` feature is on).
    pub fn new(len: u64, what: &str, visible: bool) -> Self {
        #[cfg(feature = "cli")]
        {
            let bar = if visible {
                indicatif::ProgressBar::new(len)
            } else {
                indicatif::ProgressBar::hidden()
            };
            if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
                "{{bar:40}} {{pos}}/{{len}} {what} {{elapsed}} (eta {{eta}})"
            )) {
                bar.set_style(style);
            }
            Self { bar }
        }
        #[cfg(not(feature = "cli"))]
        {
            let _ = (len, what, visible);
            Self {}
        }
    }

    /// One step done.
    pub fn inc(&self) {
        #[cfg(feature = "cli")]
        self.bar.inc(1);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        #[cfg(feature = "cli")]
        self.bar.finish_and_clear();
    }
}

/// How [`RunProgress`] shows itself on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Show {
    /// Nothing.
    Hidden,
    /// A bar if stderr is a terminal, else nothing.
    OnTerminal,
    /// A bar on a terminal, else a line every few seconds and one at the end.
    Always,
}

/// Progress of a set of runs in samples (the bar moves inside a long run) and in scenarios,
/// with the elapsed time and an estimate of the time left. Needs the `cli` feature to show
/// anything; it counts in any case.
#[derive(Debug)]
pub struct RunProgress {
    counter: SampleCounter,
    #[cfg(feature = "cli")]
    display: Option<Arc<Display>>,
}

/// What a visible [`RunProgress`] draws with.
#[cfg(feature = "cli")]
#[derive(Debug)]
struct Display {
    bar: Option<indicatif::ProgressBar>,
    total: u64,
    scenarios: u64,
    scenarios_done: AtomicU64,
    start: Instant,
    last_line: Mutex<Instant>,
}

/// Seconds between two progress lines when stderr is not a terminal.
#[cfg(feature = "cli")]
const LINE_EVERY: Duration = Duration::from_secs(5);

#[cfg(feature = "cli")]
impl Display {
    fn new(total: u64, scenarios: u64, show: Show) -> Option<Self> {
        use std::io::IsTerminal as _;
        let terminal = std::io::stderr().is_terminal();
        let bar = match (show, terminal) {
            (Show::Hidden, _) | (Show::OnTerminal, false) => return None,
            (_, true) => {
                let bar = indicatif::ProgressBar::with_draw_target(
                    Some(total),
                    indicatif::ProgressDrawTarget::stderr(),
                );
                if let Ok(style) = indicatif::ProgressStyle::with_template(
                    "{bar:40} {human_pos}/{human_len} samples, {msg}, {elapsed} (eta {eta})",
                ) {
                    bar.set_style(style);
                }
                bar.set_message(format!("0/{scenarios} scenarios"));
                Some(bar)
            }
            (Show::Always, false) => None,
        };
        let now = Instant::now();
        Some(Self {
            bar,
            total,
            scenarios,
            scenarios_done: AtomicU64::new(0),
            start: now,
            last_line: Mutex::new(now),
        })
    }

    /// `progress: D/T samples (P %), S/N scenarios, E s elapsed, ETA R s`.
    fn line(&self, done: u64) -> String {
        let elapsed = self.start.elapsed().as_secs_f64();
        let left = self.total.saturating_sub(done);
        let eta = if done == 0 {
            "?".to_owned()
        } else {
            format!("{:.0} s", elapsed / done as f64 * left as f64)
        };
        let percent = if self.total == 0 { 100.0 } else { 100.0 * done as f64 / self.total as f64 };
        format!(
            "progress: {done}/{} samples ({percent:.1} %), {}/{} scenarios, {elapsed:.1} s \
             elapsed, ETA {eta}",
            self.total,
            self.scenarios_done.load(Ordering::Relaxed),
            self.scenarios
        )
    }

    fn samples(&self, added: u64, done: u64) {
        if let Some(bar) = &self.bar {
            bar.inc(added);
            return;
        }
        let Ok(mut last) = self.last_line.lock() else { return };
        if last.elapsed() >= LINE_EVERY && done < self.total {
            *last = Instant::now();
            stderr_line(format_args!("{}", self.line(done)));
        }
    }

    fn scenario(&self) {
        let n = self.scenarios_done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(bar) = &self.bar {
            bar.set_message(format!("{n}/{} scenarios", self.scenarios));
        }
    }

    fn finish(&self, done: u64) {
        match &self.bar {
            Some(bar) => bar.finish_and_clear(),
            None => stderr_line(format_args!("{}", self.line(done))),
        }
    }
}

impl RunProgress {
    /// Progress over `total_samples` samples of `scenarios` scenarios (see
    /// [`crate::runs::sample_total`]), shown as `show` says.
    pub fn new(total_samples: u64, scenarios: u64, show: Show) -> Self {
        #[cfg(feature = "cli")]
        {
            let display = Display::new(total_samples, scenarios, show).map(Arc::new);
            let counter = match &display {
                Some(d) => {
                    let d = Arc::clone(d);
                    SampleCounter::with_listener(move |added, done| d.samples(added, done))
                }
                None => SampleCounter::new(),
            };
            Self { counter, display }
        }
        #[cfg(not(feature = "cli"))]
        {
            let _ = (total_samples, scenarios, show);
            Self { counter: SampleCounter::new() }
        }
    }

    /// The counter the runs add their samples to.
    pub fn counter(&self) -> SampleCounter {
        self.counter.clone()
    }

    /// One scenario done.
    pub fn scenario_done(&self) {
        #[cfg(feature = "cli")]
        if let Some(d) = &self.display {
            d.scenario();
        }
    }

    /// Removes the bar (or prints the last line).
    pub fn finish(&self) {
        #[cfg(feature = "cli")]
        if let Some(d) = &self.display {
            d.finish(self.counter.get());
        }
    }
}

/// A line on stderr; a closed or broken stderr is ignored (`eprintln!` would panic).
fn stderr_line(text: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{text}");
}
