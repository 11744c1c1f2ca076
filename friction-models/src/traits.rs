//! The small traits every friction model implements.

/// A friction model: the friction force for a relative velocity and, for a dynamic model,
/// its internal state (a bristle deflection, a filtered force, ...).
///
/// Static models ignore `state` and keep it at 0. The force opposes motion: for a positive
/// velocity it is positive and is subtracted from the driving force by the caller
/// (SPEC §1: the arm sees `τ = u − F`).
///
/// The state is a scalar so that a plant can carry it in its state vector and so that the
/// trait stays object safe (`dyn FrictionModel` where a scenario picks the model at run time).
pub trait FrictionModel {
    /// Friction force at relative velocity `velocity` with internal state `state`.
    fn force(&self, velocity: f64, state: f64) -> f64;

    /// Friction force when the driving (non-friction) force on the contact is `applied`.
    ///
    /// Only stick/slip models (Karnopp) use `applied`: while sticking they cancel it up to the
    /// break-away force. Every other model returns [`FrictionModel::force`].
    fn force_with_applied(&self, velocity: f64, state: f64, applied: f64) -> f64 {
        let _ = applied;
        self.force(velocity, state)
    }

    /// Time derivative of the internal state, to couple the model with an ODE integrator.
    /// Zero for static models.
    fn state_derivative(&self, velocity: f64, state: f64) -> f64;

    /// The state after a step `dt ≥ 0` with `velocity` held constant.
    ///
    /// Dynamic models use the exact solution of SPEC §2 (or an equally stable scheme), so the
    /// update is stable for any step and any stiffness. Static models return `state`.
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64;

    /// The state the model settles to at a constant velocity (0 for static models).
    fn steady_state(&self, velocity: f64) -> f64;

    /// One step: the state after `dt` with `velocity` held, and the force at that new state,
    /// `(advance(v, z, dt), force(v, advance(v, z, dt)))`. Models override it to share work
    /// between the two (LuGre evaluates its Stribeck curve once).
    #[inline]
    fn advance_with_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        let next = self.advance(velocity, state, dt);
        (next, self.force(velocity, next))
    }

    /// `(force(v, z), state_derivative(v, z))`, which an integrator needs together at every
    /// stage. Models override it to evaluate their Stribeck curve once; an override returns
    /// exactly the values of the two separate calls.
    #[inline]
    fn force_and_rate(&self, velocity: f64, state: f64) -> (f64, f64) {
        (self.force(velocity, state), self.state_derivative(velocity, state))
    }

    /// [`FrictionModel::force_and_rate`] at `(v, z)` and, if the model gives it in closed form,
    /// the Jacobian `[[∂F/∂v, ∂F/∂z], [∂ż/∂v, ∂ż/∂z]]` there (at `v = 0`, where `|v|` has a
    /// kink, the derivative from the side of `v > 0`). `None` (the default): the caller
    /// differentiates numerically.
    #[inline]
    fn linearise(&self, velocity: f64, state: f64) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
        (self.force_and_rate(velocity, state), None)
    }

    /// One step and the force averaged over it: `(advance(v, z, dt), (1/dt)∫₀^dt F(v, z(t)) dt)`
    /// along the exact solution `z(t)` with `velocity` held (`F(v, z)` at `dt = 0`).
    ///
    /// This is the force a simulator should hold over a step: for a stiff bristle the state
    /// relaxes within the step, so the force at the step's end loses the damping term
    /// `σ1 ż`, whose mean `σ1 (z(dt) − z(0))/dt` stays (it carries the bristle's response to
    /// the velocity changing from step to step). The bristle models and the filtered map
    /// give it in closed form; the default uses Simpson's rule on the state at `dt/2` (exact
    /// for static models).
    #[inline]
    fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
        if !self.is_dynamic() || dt <= 0.0 {
            return (self.advance(velocity, state, dt), self.force(velocity, state));
        }
        let half = self.advance(velocity, state, 0.5 * dt);
        let next = self.advance(velocity, half, 0.5 * dt);
        let mean = (self.force(velocity, state)
            + 4.0 * self.force(velocity, half)
            + self.force(velocity, next))
            / 6.0;
        (next, mean)
    }

    /// Whether the model has an internal state.
    fn is_dynamic(&self) -> bool;
}

/// Forwards every method (the provided ones too, so that overrides are kept) through a
/// pointer type.
macro_rules! forward_friction_model {
    ($($pointer:ty),*) => {$(
        impl<T: FrictionModel + ?Sized> FrictionModel for $pointer {
            #[inline]
            fn force(&self, velocity: f64, state: f64) -> f64 {
                (**self).force(velocity, state)
            }
            #[inline]
            fn force_with_applied(&self, velocity: f64, state: f64, applied: f64) -> f64 {
                (**self).force_with_applied(velocity, state, applied)
            }
            #[inline]
            fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
                (**self).state_derivative(velocity, state)
            }
            #[inline]
            fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
                (**self).advance(velocity, state, dt)
            }
            fn steady_state(&self, velocity: f64) -> f64 {
                (**self).steady_state(velocity)
            }
            #[inline]
            fn advance_with_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
                (**self).advance_with_force(velocity, state, dt)
            }
            #[inline]
            fn force_and_rate(&self, velocity: f64, state: f64) -> (f64, f64) {
                (**self).force_and_rate(velocity, state)
            }
            #[inline]
            fn linearise(&self, velocity: f64, state: f64) -> ((f64, f64), Option<[[f64; 2]; 2]>) {
                (**self).linearise(velocity, state)
            }
            #[inline]
            fn advance_with_mean_force(&self, velocity: f64, state: f64, dt: f64) -> (f64, f64) {
                (**self).advance_with_mean_force(velocity, state, dt)
            }
            fn is_dynamic(&self) -> bool {
                (**self).is_dynamic()
            }
        }
    )*};
}

forward_friction_model!(&T, Box<T>);

/// The [`FrictionModel`] methods of a model without state (inside its `impl` block).
macro_rules! stateless_methods {
    () => {
        fn state_derivative(&self, _velocity: f64, _state: f64) -> f64 {
            0.0
        }
        fn advance(&self, _velocity: f64, state: f64, _dt: f64) -> f64 {
            state
        }
        fn steady_state(&self, _velocity: f64) -> f64 {
            0.0
        }
        fn is_dynamic(&self) -> bool {
            false
        }
    };
}
pub(crate) use stateless_methods;

/// [`FrictionModel`] for a memoryless map: the force is [`StaticFriction::static_force`],
/// there is no state. `memoryless_friction_model!(Type)` or, for a wrapper,
/// `memoryless_friction_model!(Wrapper<M> where M: StaticFriction)`.
macro_rules! memoryless_friction_model {
    ($ty:ty $(where $param:ident: $bound:path)?) => {
        impl$(<$param: $bound>)? $crate::FrictionModel for $ty {
            #[inline]
            fn force(&self, velocity: f64, _state: f64) -> f64 {
                $crate::StaticFriction::static_force(self, velocity)
            }
            $crate::traits::stateless_methods!();
        }
    };
}
pub(crate) use memoryless_friction_model;

/// No friction at all. Handy as the plant's friction in frictionless scenarios.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoFriction;

impl FrictionModel for NoFriction {
    fn force(&self, _velocity: f64, _state: f64) -> f64 {
        0.0
    }
    stateless_methods!();
}

/// A memoryless friction map `F = g(v) sgn(v) + viscous(v)` (or a smooth version of it).
///
/// The wrappers [`crate::Regularised`], [`crate::Karnopp`], [`crate::Directional`] and
/// [`crate::Filtered`] build on this: they need the sliding level `g(v)`, the viscous part and
/// the largest force the contact holds while it sticks.
pub trait StaticFriction: FrictionModel {
    /// The friction force at velocity `v` (the model has no state).
    fn static_force(&self, velocity: f64) -> f64;

    /// The sliding level `g(v) ≥ 0` that multiplies `sgn(v)` (the Coulomb level, or the
    /// Stribeck curve).
    fn level(&self, velocity: f64) -> f64;

    /// The velocity-proportional part of the force (`fv v`).
    fn viscous_force(&self, velocity: f64) -> f64;

    /// The largest friction force the contact holds at rest when pushed in the direction of
    /// `sgn(direction)` (a magnitude, ≥ 0): `fs` with stiction, `fc` without.
    fn breakaway_force(&self, direction: f64) -> f64;
}
