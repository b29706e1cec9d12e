//! Prints the figures of merit of every scenario and controller, running the model directly
//! (no FMI), for side-by-side checks against the FMU.
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::{ControllerKind, Params, Scenario, Simulation};

fn main() {
    println!("scenario controller x_em y_em th_em v_m w_m tau1 tau2 ts settled guard");
    for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
        for controller in [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ] {
            let mut params = Params::scenario(scenario);
            params.controller = controller;
            let mut sim =
                Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).expect("valid");
            let outcome = sim.advance_to(80.0);
            let m = sim.summary();
            println!(
                "{scenario:?} {controller:?} {:.3} {:.3} {:.3} {:.3} {:.3} {:.3} {:.3} {:.2} {} {} {:?}",
                m.xe_max, m.ye_max, m.thetae_max, m.v_max, m.w_max, m.tau1_max, m.tau2_max,
                m.settling_time, m.settled, m.guard_steps, outcome.err()
            );
        }
    }
}
