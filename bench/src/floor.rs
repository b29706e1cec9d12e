//! The floor: one 80 s run as a single hand-inlined loop of exactly the arithmetic the FMU
//! must do per step, with none of the model crate's types or functions (issue 14) but its
//! maths functions (`model::maths`, the `libm` crate), so that the ratio measures our
//! overhead, not the maths library. It is the yardstick for paths (a)–(c): what they cost
//! above it is abstraction, not arithmetic.
//!
//! Per step: the plant's Euler step (1), (16); the reference's; the errors (6) with θe
//! wrapped; the model-based law (5), (17)–(29) and the velocity guard; the inverse dynamics
//! (32); the divergence check; the maxima and the three fixed-band settling trackers. Every
//! operation is written in the model's order, so the metrics match it bit for bit (a test
//! checks all three scenarios). Three `sin_cos` per step: the robot heading's serves both
//! the error rotation and the next Euler step.
//!
//! Only the model-based controller with the internal reference profile, ideal sensors and
//! non-zero initial errors (fixed settling bands) is covered: the case the tuner evaluates.

use std::f64::consts::PI;

use wmr_tracking::model::maths;
use wmr_tracking::model::params::{ControllerKind, ReferenceSource};
use wmr_tracking::model::Params;

use crate::{Outcome, STOP_TIME};

/// Why the floor cannot run a case.
#[derive(Debug, PartialEq)]
pub enum Unsupported {
    /// Not the model-based controller with the internal reference profile and ideal sensors.
    Case,
    /// An initial error is zero, so a settling band would be relative.
    RelativeBand,
    /// The run diverged (the model reports it; the floor just stops).
    Diverged,
}

/// One 80 s run from `params`, as [`crate::model_run`] computes it.
pub fn floor_run(params: &Params) -> Result<Outcome, Unsupported> {
    let sn = params.sensors;
    let ideal = [sn.position, sn.heading, sn.speed, sn.turn_rate] == [0.0; 4];
    if params.controller != ControllerKind::ModelBased
        || params.reference.source != ReferenceSource::Internal
        || !ideal
    {
        return Err(Unsupported::Case);
    }
    let law = Law::of(params);
    // The simulated robot (dynamics (16)), apart from the controller's model in `law`.
    let pl = params.plant;
    let (mr, jr, pl_l) = (pl.m * pl.r, pl.j * pl.r, pl.l);
    let rf = params.reference;
    let dt = params.step_size;
    let saturate = params.actuator_saturation;
    let lim = params.limits;
    let (tau1_lim, tau2_lim) = (lim.tau1_max, lim.tau2_max);
    let fraction = params.settling_band;
    const BOUND: f64 = 1e12;

    let i = params.initial;
    let (mut x, mut y, mut th, mut v, mut w) = (i.x0, i.y0, i.theta0, i.v0, i.w0);
    let (mut xd, mut yd, mut thd) = (rf.xd0, rf.yd0, rf.thetad0);
    let t0 = 0.0_f64;
    let (mut vd, mut wd) = (rf.vd0 + rf.vd1 * t0, rf.wd0 + rf.wd1 * t0);

    // The first sample: errors (6) and the torques (32).
    let (mut sin, mut cos) = maths::sin_cos(th);
    let (mut xe, mut ye) = rotated(sin, cos, xd - x, yd - y);
    let mut the = wrapped(thd - th);
    let (sin_e, cos_e) = maths::sin_cos(the);
    let (mut tau1, mut tau2, mut guarded) = law.torques(xe, ye, sin_e, cos_e, v, w, vd, wd);
    let position = maths::hypot(xe, ye);
    if !(position > 0.0 && the.abs() > 0.0) {
        return Err(Unsupported::RelativeBand);
    }
    let mut trackers = [
        Band::new(fraction * position),
        Band::new(fraction * position),
        Band::new(fraction * the.abs()),
    ];
    let (mut xe_max, mut ye_max, mut the_max) = (xe.abs(), ye.abs(), the.abs());
    let (mut v_max, mut w_max) = (v.abs(), w.abs());
    trackers[0].record(t0, xe.abs());
    trackers[1].record(t0, ye.abs());
    trackers[2].record(t0, the.abs());
    let (mut tau1_max, mut tau2_max, mut guard_steps) = (0.0_f64, 0.0_f64, 0_u32);

    let last = maths::floor((STOP_TIME - t0) / dt + 1e-6);
    // The step index as a float: exact for any integer below 2^53, and no u64 conversion.
    let mut index = 0.0_f64;
    while index < last {
        let t = t0 + (index + 1.0) * dt;
        // The step's maths calls first, while little is live across them: every xmm
        // register is caller-saved, so whatever is live then goes through the stack.
        let (sin_d, cos_d) = maths::sin_cos(thd);
        let nth = th + dt * w;
        let (sin_n, cos_n) = maths::sin_cos(nth);
        let nthd = thd + dt * wd;
        let nthe = wrapped(nthd - nth);
        let (sin_e, cos_e) = maths::sin_cos(nthe);

        // The plant (1), (16) and the reference, one Euler step each.
        let (ta1, ta2) = if saturate {
            (
                tau1.clamp(-tau1_lim, tau1_lim),
                tau2.clamp(-tau2_lim, tau2_lim),
            )
        } else {
            (tau1, tau2)
        };
        let v_dot = (ta1 + ta2) / mr;
        let w_dot = (ta1 - ta2) * pl_l / jr;
        (x, y, th) = (x + dt * (-v * sin), y + dt * (v * cos), nth);
        (v, w) = (v + dt * v_dot, w + dt * w_dot);
        (xd, yd, thd) = (xd + dt * (-vd * sin_d), yd + dt * (vd * cos_d), nthd);
        (vd, wd) = (rf.vd0 + rf.vd1 * t, rf.wd0 + rf.wd1 * t);
        // The torques just applied are committed; the new sample's stay pending.
        raise(&mut tau1_max, tau1.abs());
        raise(&mut tau2_max, tau2.abs());
        guard_steps += u32::from(guarded);

        // The controller's sample at the new state.
        (sin, cos) = (sin_n, cos_n);
        (xe, ye) = rotated(sin, cos, xd - x, yd - y);
        the = nthe;
        (tau1, tau2, guarded) = law.torques(xe, ye, sin_e, cos_e, v, w, vd, wd);

        let sum = x.abs()
            + y.abs()
            + th.abs()
            + v.abs()
            + w.abs()
            + xd.abs()
            + yd.abs()
            + thd.abs()
            + tau1.abs()
            + tau2.abs();
        // One test for all ten (a NaN or an infinity fails it too); exact only on failure.
        let within = |q: f64| q.abs() <= BOUND;
        if !within(sum)
            && ![x, y, th, v, w, xd, yd, thd, tau1, tau2]
                .into_iter()
                .all(within)
        {
            return Err(Unsupported::Diverged);
        }
        index += 1.0;
        // Every value is finite here (checked just above), so a comparison is `f64::max`.
        raise(&mut xe_max, xe.abs());
        raise(&mut ye_max, ye.abs());
        raise(&mut the_max, the.abs());
        raise(&mut v_max, v.abs());
        raise(&mut w_max, w.abs());
        trackers[0].record(t, xe.abs());
        trackers[1].record(t, ye.abs());
        trackers[2].record(t, the.abs());
    }

    let now = t0 + index * dt;
    let [sx, sy, sth] = trackers.map(|b| b.settling(now));
    let ratio = |value: f64, band: f64| {
        if band > 0.0 {
            value / band
        } else if value > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    };
    let band_ratio = ratio(xe.abs(), trackers[0].band)
        .max(ratio(ye.abs(), trackers[1].band))
        .max(ratio(the.abs(), trackers[2].band));
    let tau1_max = tau1_max.max(tau1.abs());
    let tau2_max = tau2_max.max(tau2.abs());
    Ok(Outcome::from_outputs(
        [
            xe_max,
            ye_max,
            the_max,
            v_max,
            w_max,
            tau1_max,
            tau2_max,
            sx.0.max(sy.0).max(sth.0),
            band_ratio,
        ],
        [
            sx.1 && sy.1 && sth.1,
            tau1_max > tau1_lim || tau2_max > tau2_lim,
        ],
        [i32::try_from(guard_steps + u32::from(guarded)).unwrap_or(i32::MAX)],
    ))
}

/// `max = max(max, value)` for a `value` that is not NaN.
#[inline(always)]
fn raise(max: &mut f64, value: f64) {
    if value > *max {
        *max = value;
    }
}

/// The reference position relative to the robot, `(dx, dy)`, rotated into the robot's
/// frame (6).
#[inline(always)]
fn rotated(sin: f64, cos: f64, dx: f64, dy: f64) -> (f64, f64) {
    (-sin * dx + cos * dy, -cos * dx + -sin * dy)
}

/// An angle wrapped to (−π, π].
#[inline(always)]
fn wrapped(a: f64) -> f64 {
    const TWO_PI: f64 = 2.0 * PI;
    let wrapped = a - TWO_PI * maths::floor((a + PI) / TWO_PI);
    if wrapped <= -PI {
        wrapped + TWO_PI
    } else {
        wrapped
    }
}

/// The model-based law (5), (17)–(29) with the guard and the inverse dynamics (32), and
/// its per-run constants, each computed as the model computes it.
struct Law {
    k1: f64,
    k2: f64,
    k3: f64,
    rho1: f64,
    rho2: f64,
    v1: f64,
    v2: f64,
    w1: f64,
    w2: f64,
    v_gap: f64,
    w_gap: f64,
    /// The minimisers' kinks.
    v_c: f64,
    w_c: f64,
    /// The guard's bounds.
    v_bound: f64,
    w_bound: f64,
    vd_dot: f64,
    wd_dot: f64,
    dt: f64,
    /// The controller's model of the robot: `m`, `J/l`, `r/2`.
    m: f64,
    inertia: f64,
    half_r: f64,
}

impl Law {
    fn of(params: &Params) -> Self {
        let g = params.gains;
        let lim = params.limits;
        let (v1, v2, w1, w2) = (lim.v_cm1, lim.v_cm2, lim.w_cm1, lim.w_cm2);
        let (v_gap, w_gap) = (v1 - v2, w1 - w2);
        let rb = params.robot;
        Self {
            k1: g.k1,
            k2: g.k2,
            k3: g.k3,
            rho1: g.rho1,
            rho2: g.rho2,
            v1,
            v2,
            w1,
            w2,
            v_gap,
            w_gap,
            v_c: v2 + 1.0 / v_gap,
            w_c: w2 + 1.0 / w_gap,
            v_bound: v1 - 0.01 * v_gap,
            w_bound: w1 - 0.01 * w_gap,
            vd_dot: params.reference.vd1,
            wd_dot: params.reference.wd1,
            dt: params.step_size,
            m: rb.m,
            inertia: rb.j / rb.l,
            half_r: 0.5 * rb.r,
        }
    }

    /// The torques `(τ1, τ2)` at errors `xe`, `ye` and `(sin θe, cos θe)`, robot velocities
    /// `v`, `w` and reference velocities `vd`, `wd`, and whether the guard bit.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn torques(
        &self,
        xe: f64,
        ye: f64,
        sin_e: f64,
        cos_e: f64,
        v: f64,
        w: f64,
        vd: f64,
        wd: f64,
    ) -> (f64, f64, bool) {
        let (k1, k2, k3) = (self.k1, self.k2, self.k3);
        let (vd_dot, wd_dot) = (self.vd_dot, self.wd_dot);
        let rxe = ye * w - v + vd * cos_e;
        let rye = -xe * w + vd * sin_e;
        let rthe = wd - w;
        let v_ai = vd * cos_e + k1 * xe;
        let w_ai = wd + k2 * vd * ye + k3 * vd * sin_e;
        let v_ai_dot = vd_dot * cos_e - vd * sin_e * rthe + k1 * rxe;
        let w_ai_dot =
            wd_dot + k2 * (vd_dot * ye + vd * rye) + k3 * (vd_dot * sin_e + vd * cos_e * rthe);
        let v_ad = v_ai_dot + vd * wd * sin_e - k1 * vd * cos_e;
        let w_ad = w_ai_dot - vd * (k2 * vd * sin_e + k3 * wd * cos_e);
        let (v1, v2, w1, w2) = (self.v1, self.v2, self.w1, self.w2);
        let v_mp = minimiser(v_ai, v1, v2, self.v_c);
        let w_mp = minimiser(w_ai, w1, w2, self.w_c);
        let v_dot = -self.rho1
            * a_inverse(v, v_ai, v1, v2)
            * (cost(v, v_ai, v1, v2, self.v_gap) - cost(v_mp, v_ai, v1, v2, self.v_gap))
            + (v - v_mp) * v_ad;
        let w_dot = -self.rho2
            * a_inverse(w, w_ai, w1, w2)
            * (cost(w, w_ai, w1, w2, self.w_gap) - cost(w_mp, w_ai, w1, w2, self.w_gap))
            + (w - w_mp) * w_ad;
        let (v_dot, v_guarded) = guard(v, v_dot, self.v_bound, self.dt);
        let (w_dot, w_guarded) = guard(w, w_dot, self.w_bound, self.dt);
        let (m, inertia) = (self.m, self.inertia);
        let tau1 = self.half_r * (m * v_dot + inertia * w_dot);
        let tau2 = self.half_r * (m * v_dot + -inertia * w_dot);
        (tau1, tau2, v_guarded || w_guarded)
    }
}

/// The minimiser (26)–(27) of one axis, `c` its kink (MODEL.md's corrected C).
#[inline(always)]
fn minimiser(u_ai: f64, cm1: f64, cm2: f64, c: f64) -> f64 {
    let magnitude = u_ai.abs();
    if magnitude > c {
        let d = magnitude - cm1;
        u_ai.signum() * ((magnitude + cm1 - (d * d + 4.0).sqrt()) / 2.0)
    } else if magnitude > cm2 {
        u_ai.signum() * cm2
    } else {
        u_ai
    }
}

/// `½(u − u_ai)² + f(u)` with the barrier (24).
#[inline(always)]
fn cost(u: f64, u_ai: f64, cm1: f64, cm2: f64, gap: f64) -> f64 {
    let d = u - u_ai;
    // Below `cm2` the barrier is 0, and adding it to a square changes no bit.
    if u.abs() > cm2 {
        0.5 * (d * d) + -maths::ln((cm1 - u.abs()) / gap)
    } else {
        0.5 * (d * d)
    }
}

/// `Ã = 1/A` of (18)–(19), 0 where `A = 0`. Below `cm2` the indicator `h` is 0, and
/// adding `sign(u)·0/(cm1 − |u|)`, a zero, changes no bit of a non-zero `A`.
#[inline(always)]
fn a_inverse(u: f64, u_ai: f64, cm1: f64, cm2: f64) -> f64 {
    let a = if u.abs() > cm2 {
        (u - u_ai) + u.signum() * 1.0 / (cm1 - u.abs())
    } else {
        u - u_ai
    };
    if a == 0.0 {
        0.0
    } else {
        1.0 / a
    }
}

/// The velocity guard: `u + u̇·dt` kept within `bound`.
#[inline(always)]
fn guard(u: f64, u_dot: f64, bound: f64, dt: f64) -> (f64, bool) {
    let next = u + u_dot * dt;
    if next > bound {
        ((bound - u) / dt, true)
    } else if next < -bound {
        ((-bound - u) / dt, true)
    } else {
        (u_dot, false)
    }
}

/// A fixed-band settling tracker: outside now, the last entry's interpolated time, the
/// previous sample.
#[derive(Clone, Copy)]
struct Band {
    band: f64,
    outside: bool,
    last_entry: f64,
    t_prev: f64,
    m_prev: f64,
}

impl Band {
    fn new(band: f64) -> Self {
        Self {
            band,
            outside: false,
            last_entry: 0.0,
            t_prev: 0.0,
            m_prev: 0.0,
        }
    }

    #[inline(always)]
    fn record(&mut self, t: f64, magnitude: f64) {
        if magnitude > self.band {
            self.outside = true;
        } else if self.outside {
            // `outside` is only ever set after a sample, so the previous one exists.
            let (t0, m0) = (self.t_prev, self.m_prev);
            self.last_entry = t0 + (t - t0) * (m0 - self.band) / (m0 - magnitude);
            self.outside = false;
        }
        (self.t_prev, self.m_prev) = (t, magnitude);
    }

    fn settling(&self, now: f64) -> (f64, bool) {
        if self.outside {
            (now, false)
        } else {
            (self.last_entry, true)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model_run;
    use wmr_tracking::model::Scenario;

    #[test]
    fn the_floor_computes_exactly_what_the_model_does() {
        for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
            let params = Params::scenario(scenario);
            assert_eq!(floor_run(&params), Ok(model_run(&params)), "{scenario:?}");
        }
    }

    #[test]
    fn the_floor_follows_the_gains_guard_and_saturation() {
        // Aggressive gains make the guard bite and the torques exceed their limits.
        let mut params = Params::scenario(Scenario::Circle);
        params.gains.k1 = 20.0;
        params.gains.k3 = 20.0;
        let outcome = floor_run(&params).unwrap();
        assert!(outcome.guard_steps > 0 && outcome.torque_limit_exceeded);
        assert_eq!(outcome, model_run(&params));
        params.actuator_saturation = true;
        assert_eq!(floor_run(&params), Ok(model_run(&params)));
        // The simulated robot apart from the controller's model.
        params.actuator_saturation = false;
        params.plant.m *= 1.2;
        params.plant.l *= 0.9;
        let mismatched = floor_run(&params).unwrap();
        assert_ne!(mismatched, outcome);
        assert_eq!(mismatched, model_run(&params));
    }

    #[test]
    fn the_floor_refuses_what_it_does_not_cover() {
        let mut params = Params::scenario(Scenario::Circle);
        params.controller = ControllerKind::Backstepping;
        assert_eq!(floor_run(&params), Err(Unsupported::Case));
        let mut params = Params::scenario(Scenario::Circle);
        params.initial.theta0 = params.reference.thetad0;
        assert_eq!(floor_run(&params), Err(Unsupported::RelativeBand));
        let mut params = Params::scenario(Scenario::Circle);
        params.sensors.heading = 0.01;
        assert_eq!(floor_run(&params), Err(Unsupported::Case));
    }
}
