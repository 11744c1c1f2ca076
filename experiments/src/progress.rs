//! Progress on stderr for long runs: an `indicatif` bar with the `cli` feature, nothing
//! without it (a library user gets no terminal output).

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
