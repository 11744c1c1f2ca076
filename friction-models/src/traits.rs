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
///
/// # Implementing it
///
/// Only [`FrictionModel::force`] is required. The state methods default to a model without
/// state (derivative 0, `advance` keeps the state, steady state 0, not dynamic), so a
/// memoryless law is one method:
///
/// ```
/// use friction_models::FrictionModel;
///
/// /// Smooth Coulomb + viscous friction, `fc tanh(v/ε) + fv v`.
/// struct SmoothCoulomb {
///     coulomb: f64,
///     viscous: f64,
///     epsilon: f64,
/// }
///
/// impl FrictionModel for SmoothCoulomb {
///     fn force(&self, velocity: f64, _state: f64) -> f64 {
///         self.coulomb * (velocity / self.epsilon).tanh() + self.viscous * velocity
///     }
/// }
///
/// let f = SmoothCoulomb { coulomb: 0.1, viscous: 0.04, epsilon: 1e-3 };
/// assert!(!f.is_dynamic());
/// let (state, mean) = f.advance_with_mean_force(1.0, 0.0, 1e-3);
/// assert_eq!(state, 0.0);
/// assert!((mean - 0.14).abs() < 1e-12);
/// // It plugs in wherever a model is expected, also behind `dyn`.
/// let boxed: Box<dyn FrictionModel> = Box::new(f);
/// assert!(boxed.force(-1.0, 0.0) < 0.0);
/// ```
///
/// A model with state overrides [`FrictionModel::state_derivative`],
/// [`FrictionModel::advance`], [`FrictionModel::steady_state`] and
/// [`FrictionModel::is_dynamic`] (which must then return `true`: the provided
/// [`FrictionModel::advance_with_mean_force`] asks it):
///
/// ```
/// use friction_models::FrictionModel;
///
/// /// The static map `fc sgn(v)` through a first-order lag `τ Ḟ = F_map − F`.
/// struct LaggedCoulomb {
///     coulomb: f64,
///     time_constant: f64,
/// }
///
/// impl LaggedCoulomb {
///     fn map(&self, v: f64) -> f64 {
///         if v == 0.0 { 0.0 } else { self.coulomb * v.signum() }
///     }
/// }
///
/// impl FrictionModel for LaggedCoulomb {
///     fn force(&self, _velocity: f64, state: f64) -> f64 {
///         state
///     }
///     fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
///         (self.map(velocity) - state) / self.time_constant
///     }
///     fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
///         let target = self.map(velocity);
///         target + (state - target) * (-dt / self.time_constant).exp()
///     }
///     fn steady_state(&self, velocity: f64) -> f64 {
///         self.map(velocity)
///     }
///     fn is_dynamic(&self) -> bool {
///         true
///     }
/// }
///
/// let f = LaggedCoulomb { coulomb: 0.1, time_constant: 0.01 };
/// let state = f.advance(1.0, 0.0, 0.05); // five time constants
/// assert!((f.force(1.0, state) - 0.1).abs() < 0.1 * 0.01);
/// ```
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
    /// Zero for static models (the default).
    #[inline]
    fn state_derivative(&self, velocity: f64, state: f64) -> f64 {
        let _ = (velocity, state);
        0.0
    }

    /// The state after a step `dt ≥ 0` with `velocity` held constant.
    ///
    /// Dynamic models use the exact solution of SPEC §2 (or an equally stable scheme), so the
    /// update is stable for any step and any stiffness. Static models return `state` (the
    /// default).
    #[inline]
    fn advance(&self, velocity: f64, state: f64, dt: f64) -> f64 {
        let _ = (velocity, dt);
        state
    }

    /// The state the model settles to at a constant velocity (0 for static models, the
    /// default).
    fn steady_state(&self, velocity: f64) -> f64 {
        let _ = velocity;
        0.0
    }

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

    /// Whether the model has an internal state (`false` by default; a model that overrides
    /// the state methods returns `true`).
    fn is_dynamic(&self) -> bool {
        false
    }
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
}

/// A memoryless friction map `F = g(v) sgn(v) + viscous(v)` (or a smooth version of it).
///
/// The wrappers [`crate::Regularised`], [`crate::Karnopp`], [`crate::Directional`] and
/// [`crate::Filtered`] build on this: they need the sliding level `g(v)`, the viscous part and
/// the largest force the contact holds while it sticks.
///
/// ```
/// use friction_models::{FrictionModel, KarnoppParams, StaticFriction};
///
/// /// Coulomb friction with a square-root viscous law, `fc sgn(v) + c √|v| sgn(v)`.
/// #[derive(Clone, Copy)]
/// struct SqrtViscous {
///     coulomb: f64,
///     c: f64,
/// }
///
/// impl FrictionModel for SqrtViscous {
///     fn force(&self, velocity: f64, _state: f64) -> f64 {
///         self.static_force(velocity)
///     }
/// }
///
/// impl StaticFriction for SqrtViscous {
///     fn static_force(&self, velocity: f64) -> f64 {
///         self.level(velocity) * friction_models::bristle::sgn(velocity)
///             + self.viscous_force(velocity)
///     }
///     fn level(&self, _velocity: f64) -> f64 {
///         self.coulomb
///     }
///     fn viscous_force(&self, velocity: f64) -> f64 {
///         self.c * velocity.abs().sqrt() * friction_models::bristle::sgn(velocity)
///     }
///     fn breakaway_force(&self, _direction: f64) -> f64 {
///         self.coulomb
///     }
/// }
///
/// // The wrappers take it: Karnopp stick/slip around the user's map.
/// let map = SqrtViscous { coulomb: 0.1, c: 0.02 };
/// let karnopp = KarnoppParams { map, stick_velocity: 1e-3 }.check()?;
/// // Sticking: the friction cancels an applied force below break-away.
/// assert_eq!(karnopp.force_with_applied(0.0, 0.0, 0.05), 0.05);
/// assert_eq!(karnopp.force_with_applied(0.0, 0.0, 0.5), 0.1);
/// # Ok::<(), friction_models::FrictionError>(())
/// ```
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

/// A bristle (LuGre-family) friction model: the bristle deflection `z` obeys
/// `ż = v − σ0 |v| z / g(v)` and the force is `F = σ0 z + σ1(v) ż + f_v(v)` (SPEC §2).
///
/// [`crate::LuGre`] and [`crate::AsymmetricLuGre`] are members, and so is [`crate::Dahl`]: the
/// member with `g = fc` and `σ1 = 0` (SPEC §2: "Dahl is LuGre with `g = fc`, `σ1 = 0`"). The
/// model-based friction observers (`observers::BristleObserver`) are generic over this trait,
/// so a user's bristle model gets the observer of Theorems 3.1/3.2 by implementing these four
/// methods; [`crate::bristle`] has the exact update a [`FrictionModel`] impl can use.
///
/// ```
/// use friction_models::BristleModel;
///
/// /// A bristle model whose level falls linearly from `fs` to `fc` (a user model).
/// struct LinearDrop {
///     sigma0: f64,
///     coulomb: f64,
///     stiction: f64,
///     drop_velocity: f64,
/// }
///
/// impl BristleModel for LinearDrop {
///     fn stiffness(&self) -> f64 {
///         self.sigma0
///     }
///     fn level(&self, velocity: f64) -> f64 {
///         let s = (velocity.abs() / self.drop_velocity).min(1.0);
///         self.stiction + (self.coulomb - self.stiction) * s
///     }
///     fn viscous_force(&self, _velocity: f64) -> f64 {
///         0.0
///     }
///     // `micro_damping` defaults to 0 (a Dahl-like member).
/// }
///
/// let m = LinearDrop { sigma0: 100.0, coulomb: 0.1, stiction: 0.15, drop_velocity: 0.1 };
/// // The bristle settles at `z = g(v)/σ0`; its force there is the level.
/// let z = m.level(1.0) / m.stiffness();
/// assert_eq!(m.bristle_derivative(1.0, z), 0.0);
/// assert!((m.bristle_force(1.0, z) - 0.1).abs() < 1e-15);
/// ```
pub trait BristleModel {
    /// The bristle stiffness `σ0 > 0`.
    fn stiffness(&self) -> f64;

    /// The sliding level `g(v) > 0` (the Stribeck curve; `fc` for Dahl).
    fn level(&self, velocity: f64) -> f64;

    /// The micro-damping `σ1(v) ≥ 0`; 0 (the default) for Dahl.
    #[inline]
    fn micro_damping(&self, velocity: f64) -> f64 {
        let _ = velocity;
        0.0
    }

    /// The viscous part of the force, `σ2 v` (`fv v` for Dahl).
    fn viscous_force(&self, velocity: f64) -> f64;

    /// `ż = v − σ0 |v| z / g(v)`.
    #[inline]
    fn bristle_derivative(&self, velocity: f64, state: f64) -> f64 {
        velocity - self.stiffness() * velocity.abs() * state / self.level(velocity)
    }

    /// `F = σ0 z + σ1(v) ż + f_v(v)`.
    #[inline]
    fn bristle_force(&self, velocity: f64, state: f64) -> f64 {
        let sigma1 = self.micro_damping(velocity);
        let damping =
            if sigma1 == 0.0 { 0.0 } else { sigma1 * self.bristle_derivative(velocity, state) };
        self.stiffness() * state + damping + self.viscous_force(velocity)
    }
}

impl<T: BristleModel + ?Sized> BristleModel for &T {
    #[inline]
    fn stiffness(&self) -> f64 {
        (**self).stiffness()
    }
    #[inline]
    fn level(&self, velocity: f64) -> f64 {
        (**self).level(velocity)
    }
    #[inline]
    fn micro_damping(&self, velocity: f64) -> f64 {
        (**self).micro_damping(velocity)
    }
    #[inline]
    fn viscous_force(&self, velocity: f64) -> f64 {
        (**self).viscous_force(velocity)
    }
}

impl BristleModel for crate::Dahl {
    #[inline]
    fn stiffness(&self) -> f64 {
        self.params().sigma0
    }
    #[inline]
    fn level(&self, _velocity: f64) -> f64 {
        self.params().coulomb
    }
    #[inline]
    fn viscous_force(&self, velocity: f64) -> f64 {
        self.params().viscous * velocity
    }
}

impl BristleModel for crate::LuGre {
    #[inline]
    fn stiffness(&self) -> f64 {
        self.params().sigma0
    }
    #[inline]
    fn level(&self, velocity: f64) -> f64 {
        self.stribeck_curve(velocity)
    }
    #[inline]
    fn micro_damping(&self, velocity: f64) -> f64 {
        crate::LuGre::micro_damping(self, velocity)
    }
    #[inline]
    fn viscous_force(&self, velocity: f64) -> f64 {
        self.params().viscous * velocity
    }
}

impl BristleModel for crate::AsymmetricLuGre {
    #[inline]
    fn stiffness(&self) -> f64 {
        self.params().sigma0
    }
    #[inline]
    fn level(&self, velocity: f64) -> f64 {
        self.stribeck_curve(velocity)
    }
    #[inline]
    fn micro_damping(&self, velocity: f64) -> f64 {
        crate::AsymmetricLuGre::micro_damping(self, velocity)
    }
    #[inline]
    fn viscous_force(&self, velocity: f64) -> f64 {
        let side = if velocity < 0.0 { &self.params().negative } else { &self.params().positive };
        side.viscous * velocity
    }
}
