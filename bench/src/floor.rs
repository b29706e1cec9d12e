//! The floor: one 80 s run as a single hand-inlined loop of exactly the arithmetic the FMU
//! must do per step, with none of the model crate's types or functions (issue 14). It is
//! the yardstick for paths (a)–(c): what they cost above it is abstraction, not arithmetic.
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
    let g = params.gains;
    let (k1, k2, k3, rho1, rho2) = (g.k1, g.k2, g.k3, g.rho1, g.rho2);
    let lim = params.limits;
    let (v1, v2, w1, w2) = (lim.v_cm1, lim.v_cm2, lim.w_cm1, lim.w_cm2);
    // The controller's model of the robot (inverse dynamics), and the simulated robot.
    let rb = params.robot;
    let (m, j, l, r) = (rb.m, rb.j, rb.l, rb.r);
    let pl = params.plant;
    let rf = params.reference;
    let dt = params.step_size;
    let saturate = params.actuator_saturation;
    let (tau1_lim, tau2_lim) = (lim.tau1_max, lim.tau2_max);
    let fraction = params.settling_band;
    // Constants of the loop, each computed as the model computes it.
    let (v_gap, w_gap) = (v1 - v2, w1 - w2);
    let (v_c, w_c) = (v2 + 1.0 / v_gap, w2 + 1.0 / w_gap);
    let (v_bound, w_bound) = (v1 - 0.01 * v_gap, w1 - 0.01 * w_gap);
    let inertia = j / l;
    let half_r = 0.5 * r;
    let (mr, jr, pl_l) = (pl.m * pl.r, pl.j * pl.r, pl.l);
    const TWO_PI: f64 = 2.0 * PI;
    const BOUND: f64 = 1e12;

    let i = params.initial;
    let (mut x, mut y, mut th, mut v, mut w) = (i.x0, i.y0, i.theta0, i.v0, i.w0);
    let (mut xd, mut yd, mut thd) = (rf.xd0, rf.yd0, rf.thetad0);
    let t0 = 0.0_f64;
    let (mut vd, mut wd) = (rf.vd0 + rf.vd1 * t0, rf.wd0 + rf.wd1 * t0);
    let (vd_dot, wd_dot) = (rf.vd1, rf.wd1);

    // One control sample: errors (6) and the torques (32) of the law (17) with the guard.
    // A macro, not a function, so the loop body is one piece of straight-line code.
    macro_rules! sample {
        ($sin:expr, $cos:expr) => {{
            let (sin, cos) = ($sin, $cos);
            let (dx, dy) = (xd - x, yd - y);
            let xe = -sin * dx + cos * dy;
            let ye = -cos * dx + -sin * dy;
            let a = thd - th;
            let wrapped = a - TWO_PI * maths::floor((a + PI) / TWO_PI);
            let the = if wrapped <= -PI {
                wrapped + TWO_PI
            } else {
                wrapped
            };
            let (sin_e, cos_e) = maths::sin_cos(the);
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
            let v_mp = minimiser(v_ai, v1, v2, v_c);
            let w_mp = minimiser(w_ai, w1, w2, w_c);
            let v_dot = -rho1
                * a_inverse(v, v_ai, v1, v2)
                * (cost(v, v_ai, v1, v2, v_gap) - cost(v_mp, v_ai, v1, v2, v_gap))
                + (v - v_mp) * v_ad;
            let w_dot = -rho2
                * a_inverse(w, w_ai, w1, w2)
                * (cost(w, w_ai, w1, w2, w_gap) - cost(w_mp, w_ai, w1, w2, w_gap))
                + (w - w_mp) * w_ad;
            let (v_dot, v_guarded) = guard(v, v_dot, v_bound, dt);
            let (w_dot, w_guarded) = guard(w, w_dot, w_bound, dt);
            let tau1 = half_r * (m * v_dot + inertia * w_dot);
            let tau2 = half_r * (m * v_dot + -inertia * w_dot);
            (xe, ye, the, tau1, tau2, v_guarded || w_guarded)
        }};
    }

    let (mut sin, mut cos) = maths::sin_cos(th);
    let (mut xe, mut ye, mut the, mut tau1, mut tau2, mut guarded) = sample!(sin, cos);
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
    let mut index: u64 = 0;
    while (index as f64) < last {
        let t = t0 + (index + 1) as f64 * dt;
        let (ta1, ta2) = if saturate {
            (
                tau1.clamp(-tau1_lim, tau1_lim),
                tau2.clamp(-tau2_lim, tau2_lim),
            )
        } else {
            (tau1, tau2)
        };
        // The plant (1), (16), and the reference, one Euler step each.
        let v_dot = (ta1 + ta2) / mr;
        let w_dot = (ta1 - ta2) * pl_l / jr;
        let (nx, ny, nth) = (x + dt * (-v * sin), y + dt * (v * cos), th + dt * w);
        let (nv, nw) = (v + dt * v_dot, w + dt * w_dot);
        let (sd, cd) = maths::sin_cos(thd);
        let (nxd, nyd, nthd) = (xd + dt * (-vd * sd), yd + dt * (vd * cd), thd + dt * wd);
        let (pt1, pt2, pg) = (tau1, tau2, guarded);
        (x, y, th, v, w, xd, yd, thd) = (nx, ny, nth, nv, nw, nxd, nyd, nthd);
        (vd, wd) = (rf.vd0 + rf.vd1 * t, rf.wd0 + rf.wd1 * t);
        (sin, cos) = maths::sin_cos(th);
        (xe, ye, the, tau1, tau2, guarded) = sample!(sin, cos);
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
        tau1_max = tau1_max.max(pt1.abs());
        tau2_max = tau2_max.max(pt2.abs());
        guard_steps += u32::from(pg);
        index += 1;
        xe_max = xe_max.max(xe.abs());
        ye_max = ye_max.max(ye.abs());
        the_max = the_max.max(the.abs());
        v_max = v_max.max(v.abs());
        w_max = w_max.max(w.abs());
        trackers[0].record(t, xe.abs());
        trackers[1].record(t, ye.abs());
        trackers[2].record(t, the.abs());
    }

    let now = t0 + index as f64 * dt;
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
    let f = if u.abs() > cm2 {
        -maths::ln((cm1 - u.abs()) / gap)
    } else {
        0.0
    };
    0.5 * (d * d) + f
}

/// `Ã = 1/A` of (18)–(19), 0 where `A = 0`.
#[inline(always)]
fn a_inverse(u: f64, u_ai: f64, cm1: f64, cm2: f64) -> f64 {
    let h = if u.abs() > cm2 { 1.0 } else { 0.0 };
    let a = (u - u_ai) + u.signum() * h / (cm1 - u.abs());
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
