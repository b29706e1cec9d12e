//! The paper's model-based controller (eqs. 5, 17–29) with the discrete-time velocity guard
//! of MODEL.md §4.
#![forbid(unsafe_code)]

use super::controller::{Acceleration, ControlInput};
use super::maths;
use super::params::{ModelBasedGains, Params};

/// Fraction of `cm1 − cm2` the guard keeps between the next velocity and the limit `cm1`.
const GUARD_MARGIN: f64 = 0.01;

/// The velocity constraint of one axis: `|u| < cm1`, with the barrier active above `cm2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Barrier {
    /// Outer limit.
    pub cm1: f64,
    /// Inner threshold, `0 < cm2 < cm1`.
    pub cm2: f64,
    /// `cm1 − cm2`, computed once like the two below.
    gap: f64,
    /// [`Barrier::c`].
    kink: f64,
    /// [`Barrier::guard_bound`].
    bound: f64,
}

impl Barrier {
    /// The constraint `|u| < cm1` with the barrier above `cm2`.
    pub fn new(cm1: f64, cm2: f64) -> Self {
        let gap = cm1 - cm2;
        Self {
            cm1,
            cm2,
            gap,
            kink: cm2 + 1.0 / gap,
            bound: cm1 - GUARD_MARGIN * gap,
        }
    }

    /// Barrier (24); only defined for `|u| < cm1`.
    #[inline]
    pub fn f(&self, u: f64) -> f64 {
        if u.abs() > self.cm2 {
            -maths::ln((self.cm1 - u.abs()) / self.gap)
        } else {
            0.0
        }
    }

    /// Indicator (20).
    #[inline]
    pub fn h(&self, u: f64) -> f64 {
        if u.abs() > self.cm2 {
            1.0
        } else {
            0.0
        }
    }

    /// Where the minimiser (26)–(27) leaves the kink at `cm2` (MODEL.md's corrected C).
    #[inline]
    pub fn c(&self) -> f64 {
        self.kink
    }

    /// The minimiser `u_mp` of `½(u − u_ai)² + f(u)` (26)–(27).
    #[inline]
    pub fn minimiser(&self, u_ai: f64) -> f64 {
        let magnitude = u_ai.abs();
        if magnitude > self.c() {
            let b = (magnitude + self.cm1 - ((magnitude - self.cm1).powi(2) + 4.0).sqrt()) / 2.0;
            u_ai.signum() * b
        } else if magnitude > self.cm2 {
            u_ai.signum() * self.cm2
        } else {
            u_ai
        }
    }

    /// The cost `½(u − u_ai)² + f(u)` that `u_mp` minimises.
    #[inline]
    pub fn cost(&self, u: f64, u_ai: f64) -> f64 {
        let square = 0.5 * (u - u_ai).powi(2);
        // Below cm2 the barrier is 0, and adding it to a square changes no bit.
        if u.abs() > self.cm2 {
            square + self.f(u)
        } else {
            square
        }
    }

    /// Lyapunov term (22)–(23): the cost above its minimum, so `V ≥ 0`.
    #[inline]
    pub fn lyapunov(&self, u: f64, u_ai: f64, u_mp: f64) -> f64 {
        self.cost(u, u_ai) - self.cost(u_mp, u_ai)
    }

    /// `Ã = 1/A` of (18)–(19), 0 where `A = 0`.
    #[inline]
    pub fn a_inverse(&self, u: f64, u_ai: f64) -> f64 {
        // Below cm2 the indicator is 0, and adding sign(u)·0/(cm1 − |u|), a zero, changes
        // no bit of a non-zero A.
        let a = if self.h(u) == 0.0 {
            u - u_ai
        } else {
            (u - u_ai) + u.signum() * self.h(u) / (self.cm1 - u.abs())
        };
        if a == 0.0 {
            0.0
        } else {
            1.0 / a
        }
    }

    /// The largest |u| the guard lets the next step reach.
    #[inline]
    pub fn guard_bound(&self) -> f64 {
        self.bound
    }
}

/// Limits `u̇` so that `u + u̇·dt` stays within the guard bound; returns whether it bit.
#[inline]
fn guard(barrier: &Barrier, u: f64, u_dot: f64, dt: f64) -> (f64, bool) {
    let bound = barrier.guard_bound();
    let next = u + u_dot * dt;
    if next > bound {
        ((bound - u) / dt, true)
    } else if next < -bound {
        ((-bound - u) / dt, true)
    } else {
        (u_dot, false)
    }
}

/// The law with its per-run constants: built once per run of steps, not every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelBased {
    gains: ModelBasedGains,
    linear: Barrier,
    angular: Barrier,
    dt: f64,
}

impl ModelBased {
    /// The law of `params`: its gains, limits and step.
    pub fn new(params: &Params) -> Self {
        let l = params.limits;
        Self {
            gains: params.gains,
            linear: Barrier::new(l.v_cm1, l.v_cm2),
            angular: Barrier::new(l.w_cm1, l.w_cm2),
            dt: params.step_size,
        }
    }

    /// Acceleration command (17), then the velocity guard.
    // Inlined: the loop's step is then one function, like the floor (BENCHMARKS.md).
    #[inline(always)]
    pub fn acceleration(&self, input: &ControlInput) -> Acceleration {
        let g = self.gains;
        let e = input.error;
        let r = input.reference;
        let (v, w) = (input.v, input.w);
        let (sin_e, cos_e) = maths::sin_cos(e.thetae);
        let rate = e.rate_at((sin_e, cos_e), v, w, r.vd, r.wd);

        // Auxiliary velocities (5) and their exact derivatives through (7).
        let v_ai = r.vd * cos_e + g.k1 * e.xe;
        let w_ai = r.wd + g.k2 * r.vd * e.ye + g.k3 * r.vd * sin_e;
        let v_ai_dot = r.vd_dot * cos_e - r.vd * sin_e * rate.thetae + g.k1 * rate.xe;
        let w_ai_dot = r.wd_dot
            + g.k2 * (r.vd_dot * e.ye + r.vd * rate.ye)
            + g.k3 * (r.vd_dot * sin_e + r.vd * cos_e * rate.thetae);

        // (29).
        let v_ad = v_ai_dot + r.vd * r.wd * sin_e - g.k1 * r.vd * cos_e;
        let w_ad = w_ai_dot - r.vd * (g.k2 * r.vd * sin_e + g.k3 * r.wd * cos_e);

        let (linear, angular) = (&self.linear, &self.angular);
        let v_mp = linear.minimiser(v_ai);
        let w_mp = angular.minimiser(w_ai);

        // Control law (17), exactly as printed.
        let v_dot = -g.rho1 * linear.a_inverse(v, v_ai) * linear.lyapunov(v, v_ai, v_mp)
            + (v - v_mp) * v_ad;
        let w_dot = -g.rho2 * angular.a_inverse(w, w_ai) * angular.lyapunov(w, w_ai, w_mp)
            + (w - w_mp) * w_ad;

        let (v_dot, v_guarded) = guard(linear, v, v_dot, self.dt);
        let (w_dot, w_guarded) = guard(angular, w, w_dot, self.dt);
        Acceleration {
            v_dot,
            w_dot,
            guarded: v_guarded || w_guarded,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn paper_linear() -> Barrier {
        Barrier::new(1.5, 1.3)
    }

    #[test]
    fn minimiser_is_continuous_at_c() {
        let b = paper_linear();
        let c = b.c();
        let below = b.minimiser(c - 1e-9);
        let above = b.minimiser(c + 1e-9);
        assert!((below - above).abs() < 1e-6, "{below} vs {above}");
    }

    proptest! {
        /// u_mp minimises the cost over a fine grid of (−cm1, cm1), and V ≥ 0 everywhere.
        #[test]
        fn minimiser_minimises_and_v_is_nonnegative(
            u_ai in -6.0..6.0f64, cm2 in 0.1..2.0f64, gap in 0.05..1.0f64, u_frac in -0.999..0.999f64,
        ) {
            let b = Barrier::new(cm2 + gap, cm2);
            let u_mp = b.minimiser(u_ai);
            prop_assert!(u_mp.abs() < b.cm1);
            let best = b.cost(u_mp, u_ai);
            for i in 1..2000 {
                let u = -b.cm1 + 2.0 * b.cm1 * f64::from(i) / 2000.0;
                prop_assert!(b.cost(u, u_ai) >= best - 1e-9, "u={u} beats u_mp={u_mp}");
            }
            let u = u_frac * b.cm1;
            prop_assert!(b.lyapunov(u, u_ai, u_mp) >= -1e-12);
        }
    }

    #[test]
    fn guard_keeps_velocity_inside() {
        let b = paper_linear();
        let (u_dot, bit) = guard(&b, 1.45, 100.0, 0.01);
        assert!(bit);
        assert!((1.45 + u_dot * 0.01 - b.guard_bound()).abs() < 1e-12);
        let (u_dot, bit) = guard(&b, 0.0, 1.0, 0.01);
        assert!(!bit);
        assert_eq!(u_dot, 1.0);
    }
}
