//! Direction-dependent (asymmetric) static friction: one map per direction of motion.

use crate::traits::StaticFriction;

/// A pair of static maps, `positive` for `v > 0` and `negative` for `v < 0` (and 0 at `v = 0`).
///
/// Both maps are given in the usual form with positive levels: the negative-direction force is
/// `negative.static_force(v)`, e.g. `−fc⁻ + fv⁻ v` for `v < 0`. The thesis's lab static
/// model (§7, SPEC §5.2 `lab-static`) is a `Directional<CoulombViscous>`: two parameters per
/// direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Directional<M> {
    positive: M,
    negative: M,
}

impl<M> Directional<M> {
    /// Pairs two validated maps.
    pub fn new(positive: M, negative: M) -> Self {
        Self { positive, negative }
    }
    /// The map for positive velocities.
    pub fn positive(&self) -> &M {
        &self.positive
    }
    /// The map for negative velocities.
    pub fn negative(&self) -> &M {
        &self.negative
    }
    #[inline]
    fn side(&self, velocity: f64) -> &M {
        if velocity < 0.0 { &self.negative } else { &self.positive }
    }
}

crate::traits::memoryless_friction_model!(Directional<M> where M: StaticFriction);

impl<M: StaticFriction> StaticFriction for Directional<M> {
    #[inline]
    fn static_force(&self, velocity: f64) -> f64 {
        self.side(velocity).static_force(velocity)
    }
    #[inline]
    fn level(&self, velocity: f64) -> f64 {
        self.side(velocity).level(velocity)
    }
    #[inline]
    fn viscous_force(&self, velocity: f64) -> f64 {
        self.side(velocity).viscous_force(velocity)
    }
    fn breakaway_force(&self, direction: f64) -> f64 {
        if direction < 0.0 {
            self.negative.breakaway_force(direction)
        } else {
            self.positive.breakaway_force(direction)
        }
    }
}
