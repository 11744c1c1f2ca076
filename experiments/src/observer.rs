//! The friction observers of a scenario, chosen at run time (SPEC §3.3 and beyond): one enum
//! over the observers crate's observers, as [`crate::compensation`] is for the compensators.

use observers::{
    AdaptiveLuGreObserver, DahlObserver, DisturbanceObserver, FrictionObserver, LuGreObserver,
    ObserverError, ObserverInput,
};

use crate::sim::NoObserver;

/// Wraps an observer so that its passive output is `y = −2 R v`, formed from the
/// state-feedback output the loop provides (`observers::lq::passive_output_from_control`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqPassiveOutput<O> {
    /// The wrapped observer.
    pub inner: O,
    /// The mode's `R`.
    pub r: f64,
}

impl<O> LqPassiveOutput<O> {
    #[inline]
    fn with_output(&self, input: &ObserverInput) -> ObserverInput {
        ObserverInput {
            passive_output: observers::lq::passive_output_from_control(self.r, input.control),
            ..*input
        }
    }
}

impl<O: FrictionObserver> FrictionObserver for LqPassiveOutput<O> {
    #[inline]
    fn estimate(&self, input: &ObserverInput) -> f64 {
        self.inner.estimate(&self.with_output(input))
    }
    #[inline]
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<(), ObserverError> {
        let i = self.with_output(input);
        self.inner.update(&i, h)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
    fn state(&self) -> f64 {
        self.inner.state()
    }
}

/// The observers a scenario can run.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyObserver {
    /// No observer.
    None(NoObserver),
    /// The Dahl observer (thesis §3).
    Dahl(DahlObserver),
    /// The LuGre observer, its passive output formed from the LQ loop's `v`.
    LuGre(LqPassiveOutput<LuGreObserver>),
    /// The disturbance observer.
    Disturbance(DisturbanceObserver),
    /// The adaptive LuGre observer, its passive output formed from the LQ loop's `v`.
    AdaptiveLuGre(LqPassiveOutput<AdaptiveLuGreObserver>),
}

impl Default for AnyObserver {
    fn default() -> Self {
        Self::None(NoObserver)
    }
}

impl AnyObserver {
    /// Whether this is an actual observer (its estimate feeds an observer compensator).
    pub fn is_some(&self) -> bool {
        !matches!(self, Self::None(_))
    }
}

macro_rules! each {
    ($self:expr, $o:ident => $body:expr) => {
        match $self {
            AnyObserver::None($o) => $body,
            AnyObserver::Dahl($o) => $body,
            AnyObserver::LuGre($o) => $body,
            AnyObserver::Disturbance($o) => $body,
            AnyObserver::AdaptiveLuGre($o) => $body,
        }
    };
}

impl FrictionObserver for AnyObserver {
    #[inline]
    fn estimate(&self, input: &ObserverInput) -> f64 {
        each!(self, o => o.estimate(input))
    }
    #[inline]
    fn update(&mut self, input: &ObserverInput, h: f64) -> Result<(), ObserverError> {
        each!(self, o => o.update(input, h))
    }
    fn reset(&mut self) {
        each!(self, o => o.reset());
    }
    fn state(&self) -> f64 {
        each!(self, o => o.state())
    }
}
