//! Parameters of the Furuta pendulum (SPEC §1.1, §1.2).

use crate::error::{DynamicsError, Result, finite, non_negative, positive};

/// Unchecked lumped parameters (SPEC §1.1); [`LumpedParams::check`] validates them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LumpedParams {
    /// Pendulum inertia about its pivot `Jp` (thesis `a`), kg·m².
    pub jp: f64,
    /// Arm inertia about the motor axis `Ja` (thesis `b`), kg·m².
    pub ja: f64,
    /// Coupling `γ` = pendulum mass × arm length × pendulum centre-of-mass distance (thesis `c`).
    pub gamma: f64,
    /// Gravity term `δ` = pendulum mass × g × centre-of-mass distance (thesis `d`), N·m.
    pub delta: f64,
}

impl LumpedParams {
    /// Validates: `Jp`, `Ja` positive and finite, `γ` finite, `δ ≥ 0`, and `Jp·Ja > γ²` so
    /// that the inertia matrix `M(θ)` is positive definite for every `θ`.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] naming the first bad field, or
    /// [`DynamicsError::SingularInertia`].
    pub fn check(self) -> Result<FurutaParams> {
        positive("jp", self.jp)?;
        positive("ja", self.ja)?;
        finite("gamma", self.gamma)?;
        non_negative("delta", self.delta)?;
        let jp_ja = self.jp * self.ja;
        let gamma_squared = self.gamma * self.gamma;
        if jp_ja <= gamma_squared {
            return Err(DynamicsError::SingularInertia { jp_ja, gamma_squared });
        }
        Ok(FurutaParams { p: self })
    }
}

/// Checked lumped parameters of a Furuta pendulum.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "LumpedParams", into = "LumpedParams")
)]
pub struct FurutaParams {
    p: LumpedParams,
}

impl FurutaParams {
    /// The Lund robot-lab pendulum (SPEC §1.2), `PhysicalParams::lund_2002().lumped()`.
    pub fn lund_2002() -> Self {
        // The preset's derived numbers satisfy every check (tested), so no re-validation.
        Self { p: PhysicalParams::lund_2002().lumped() }
    }

    /// Pendulum inertia `Jp`.
    #[inline]
    pub fn jp(&self) -> f64 {
        self.p.jp
    }
    /// Arm inertia `Ja`.
    #[inline]
    pub fn ja(&self) -> f64 {
        self.p.ja
    }
    /// Coupling `γ`.
    #[inline]
    pub fn gamma(&self) -> f64 {
        self.p.gamma
    }
    /// Gravity term `δ`.
    #[inline]
    pub fn delta(&self) -> f64 {
        self.p.delta
    }
    /// `D = Jp Ja − γ²` (> 0), the determinant of `M(0)` (SPEC §1.4).
    #[inline]
    pub fn determinant_upright(&self) -> f64 {
        self.p.jp * self.p.ja - self.p.gamma * self.p.gamma
    }
    /// The unchecked parameters, e.g. to modify one and check again.
    pub fn lumped(&self) -> LumpedParams {
        self.p
    }
    /// Angular frequency of small oscillations about the hanging position θ = π with the arm
    /// free: `sqrt(δ Ja / (Jp Ja − γ²))` (rad/s).
    pub fn hanging_frequency(&self) -> f64 {
        (self.p.delta * self.p.ja / self.determinant_upright()).sqrt()
    }
}

/// Physical parameters of a Furuta pendulum built like the Lund one (SPEC §1.2): a rod with a
/// tip mass on an arm whose inertia was measured as a physical pendulum.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PhysicalParams {
    /// Pendulum length `lp` (m).
    pub pendulum_length: f64,
    /// Pendulum tip mass `M` (kg).
    pub tip_mass: f64,
    /// Pendulum rod mass `mpa` (kg).
    pub rod_mass: f64,
    /// Arm length `r` (m).
    pub arm_length: f64,
    /// Arm centre-of-mass distance `r_cm` (m).
    pub arm_center_of_mass: f64,
    /// Arm mass `ma` (kg).
    pub arm_mass: f64,
    /// Measured natural frequency of the arm swinging as a physical pendulum `wa` (rad/s).
    pub arm_natural_frequency: f64,
    /// Motor inertia `Jm` (kg·m²).
    pub motor_inertia: f64,
    /// Gravitational acceleration `g` (m/s²).
    pub g: f64,
}

impl PhysicalParams {
    /// The Lund lab's 2002 parameter file (SPEC §1.2).
    pub fn lund_2002() -> Self {
        Self {
            pendulum_length: 0.421,
            tip_mass: 0.015,
            rod_mass: 0.020,
            arm_length: 0.245,
            arm_center_of_mass: 0.044,
            arm_mass: 0.165,
            arm_natural_frequency: 1.133 * 2.0 * core::f64::consts::PI,
            motor_inertia: 3.81e-5,
            g: 9.81,
        }
    }

    /// Pendulum centre-of-mass distance from the pivot,
    /// `l = (mpa/2 + M)/(mpa + M) · lp`.
    pub fn pendulum_center_of_mass(&self) -> f64 {
        (self.rod_mass / 2.0 + self.tip_mass) / (self.rod_mass + self.tip_mass)
            * self.pendulum_length
    }

    /// Arm inertia from its measured natural frequency, `Jarm = ma g r_cm / wa²`.
    pub fn arm_inertia(&self) -> f64 {
        self.arm_mass * self.g * self.arm_center_of_mass
            / (self.arm_natural_frequency * self.arm_natural_frequency)
    }

    /// The lumped parameters (SPEC §1.2):
    /// `Jp = (mpa/3 + M) lp²`, `Ja = Jarm + Jm + (mpa + M) r²`, `γ = (mpa + M) r l`,
    /// `δ = (mpa + M) l g`. Unchecked: call [`LumpedParams::check`].
    pub fn lumped(&self) -> LumpedParams {
        let m = self.rod_mass + self.tip_mass;
        let l = self.pendulum_center_of_mass();
        let r = self.arm_length;
        LumpedParams {
            jp: (self.rod_mass / 3.0 + self.tip_mass) * self.pendulum_length * self.pendulum_length,
            ja: self.arm_inertia() + self.motor_inertia + m * r * r,
            gamma: m * r * l,
            delta: m * l * self.g,
        }
    }
}

/// The point-mass Furuta pendulum of the thesis: arm mass `m1` and pendulum mass `m2`
/// concentrated at the arm tip (distance `l1`) and at the pendulum tip (distance `l2`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PointMassParams {
    /// Arm tip mass `m1` (kg).
    pub m1: f64,
    /// Pendulum mass `m2` (kg).
    pub m2: f64,
    /// Arm length `l1` (m).
    pub l1: f64,
    /// Pendulum length `l2` (m).
    pub l2: f64,
    /// Gravitational acceleration `g` (m/s²).
    pub g: f64,
}

impl PointMassParams {
    /// Lumped parameters with the SPEC §1.1 erratum applied: `Jp = m2 l2²`,
    /// `Ja = (m1 + m2) l1²`, `γ = m2 l1 l2`, `δ = g m2 l2`. Unchecked.
    ///
    /// Note that a pure point-mass model has `Jp Ja − γ² = m1 m2 l1² l2²`, so `m1 > 0` is
    /// needed for [`LumpedParams::check`] to accept it.
    pub fn lumped(&self) -> LumpedParams {
        LumpedParams {
            jp: self.m2 * self.l2 * self.l2,
            ja: (self.m1 + self.m2) * self.l1 * self.l1,
            gamma: self.m2 * self.l1 * self.l2,
            delta: self.g * self.m2 * self.l2,
        }
    }
}

impl TryFrom<LumpedParams> for FurutaParams {
    type Error = DynamicsError;

    /// [`LumpedParams::check`].
    fn try_from(p: LumpedParams) -> Result<Self> {
        p.check()
    }
}

impl From<FurutaParams> for LumpedParams {
    fn from(p: FurutaParams) -> Self {
        p.p
    }
}
