//! A digest of every output of the model loop, to check that a change of the loop keeps
//! every bit: run it before and after, and diff (BENCHMARKS.md, issue 18).
//!
//! ```sh
//! cargo run --release -p wmr-bench --example outputs_digest > before.txt
//! ```
//!
//! For 3 scenarios × 3 controllers × 7 variants (the paper's gains, aggressive gains, with
//! saturation, quantised heading and speed, quantised position with a heavier plant, the
//! guard biting, a diverging run) it hashes, per way of stepping, the `Debug` text (which
//! prints every `f64` exactly) of each sample and summary: `advance_to` on a 10 ms, 0.5 s,
//! 13 ms and one 80 s grid, single `step`s, reference inputs changed every 7 samples, and the
//! split controller and plant wired at the step.

use std::fmt::Debug;

use wmr_tracking::model::params::ControllerKind;
use wmr_tracking::model::plant::Torques;
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::{ControllerRun, Params, PlantRun, ReferenceSource, Scenario, Simulation};

/// The hash of everything one way of stepping printed.
#[derive(Default)]
struct Digest(crc32fast::Hasher, u64);

impl Digest {
    fn add(&mut self, value: &impl Debug) {
        self.0.update(format!("{value:?}\n").as_bytes());
        self.1 += 1;
    }

    fn line(self, case: &str, mode: &str) -> String {
        format!(
            "{case} {mode}: {} records, crc32 {:08x}",
            self.1,
            self.0.finalize()
        )
    }
}

fn variants(base: Params) -> Vec<(String, Params)> {
    let mut out = vec![("default".to_string(), base)];
    let mut p = base;
    p.gains.k1 = 20.0;
    p.gains.k3 = 20.0;
    p.backstepping.c1 *= 3.0;
    p.sliding_mode.alpha1 *= 3.0;
    out.push(("aggressive".into(), p));
    let mut q = p;
    q.actuator_saturation = true;
    out.push(("saturated".into(), q));
    let mut q = base;
    q.sensors.heading = 0.01;
    q.sensors.speed = 0.001;
    out.push(("quantised_heading_speed".into(), q));
    let mut q = base;
    q.sensors.position = 0.001;
    q.sensors.turn_rate = 0.002;
    q.plant.m *= 1.2;
    q.plant.l *= 0.9;
    out.push(("quantised_position_heavier".into(), q));
    let mut q = base;
    q.gains.rho1 = 30.0;
    q.gains.rho2 = 30.0;
    q.gains.k1 = 50.0;
    out.push(("guard".into(), q));
    let mut q = base;
    q.backstepping.c1 = 1e9;
    q.gains.k1 = 1e9;
    q.sliding_mode.alpha1 = 1e9;
    out.push(("diverging".into(), q));
    out
}

fn main() {
    for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
        for controller in [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ] {
            let mut base = Params::scenario(scenario);
            base.controller = controller;
            for (name, params) in variants(base) {
                let tag = format!("{scenario:?}/{controller:?}/{name}");
                // The 10 ms grid: every sample.
                let mut sim =
                    Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
                let mut d = Digest::default();
                d.add(&(sim.sample(), sim.summary()));
                for k in 1..=8000 {
                    let r = sim.advance_to(k as f64 * 0.01);
                    d.add(&(&r, sim.sample(), sim.summary()));
                    if r.is_err() {
                        break;
                    }
                }
                println!("{}", d.line(&tag, "10 ms"));
                // 0.5 s and 13 ms grids, and one 80 s step.
                for h in [0.5, 80.0, 0.013] {
                    let mut sim =
                        Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
                    let mut d = Digest::default();
                    let mut t = 0.0;
                    while t < 80.0 {
                        t += h;
                        let r = sim.advance_to(t);
                        d.add(&(&r, sim.sample(), sim.summary(), sim.time()));
                        if r.is_err() {
                            break;
                        }
                    }
                    println!("{}", d.line(&tag, &format!("{h} s")));
                }
                // Single steps.
                let mut sim =
                    Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
                let mut d = Digest::default();
                for _ in 0..500 {
                    let r = sim.step();
                    d.add(&(&r, sim.sample()));
                }
                println!("{}", d.line(&tag, "step"));
                // Reference from the inputs, changed every 7 samples.
                let mut p = params;
                p.reference.source = ReferenceSource::Inputs;
                let mut sim = Simulation::new(
                    p,
                    0.0,
                    ReferenceVelocity {
                        vd: 0.2,
                        wd: 0.1,
                        vd_dot: 0.0,
                        wd_dot: 0.0,
                    },
                    0,
                )
                .unwrap();
                let mut d = Digest::default();
                for k in 1..=2000 {
                    if k % 7 == 0 {
                        let f = k as f64 * 1e-3;
                        sim.set_reference_inputs(ReferenceVelocity {
                            vd: 0.2 + f,
                            wd: 0.1 - f,
                            vd_dot: 1e-3,
                            wd_dot: -1e-3,
                        });
                    }
                    let r = sim.advance_to(k as f64 * 0.01);
                    d.add(&(&r, sim.sample(), sim.summary()));
                    if r.is_err() {
                        break;
                    }
                }
                println!("{}", d.line(&tag, "inputs"));
                // Split: controller and plant wired at the step.
                let mut plant = PlantRun::new(params, 0.0, Torques::default()).unwrap();
                let mut ctrl = ControllerRun::new(
                    params,
                    0.0,
                    ReferenceVelocity::default(),
                    *plant.state(),
                    0,
                )
                .unwrap();
                let mut d = Digest::default();
                for k in 1..=3000 {
                    plant.set_torques(ctrl.sample().torques);
                    let a = plant.advance_to(k as f64 * 0.01);
                    let b = ctrl.advance_to(k as f64 * 0.01);
                    let m = ctrl.measure(*plant.state(), ReferenceVelocity::default());
                    d.add(&(&a, &b, m.is_ok(), ctrl.sample(), ctrl.summary()));
                    if a.is_err() || b.is_err() || m.is_err() {
                        break;
                    }
                }
                println!("{}", d.line(&tag, "split"));
            }
        }
    }
}
