//! The Model Exchange calls of both versions, on any slot, through the harness's one handle
//! for them (`wmr_fmi_harness::model_exchange::Me`), and fmi3InstantiateModelExchange.
#![allow(unsafe_code)]

use std::ffi::CString;
use std::ptr::null;

use wmr_fmi_harness::model_exchange::Me;
use wmr_fmi_harness::Status;
use wmr_tracking::core::{FmiVersion, Interface};
use wmr_tracking::fmi3::ffi;

use super::{c_string, fmu_of_choice, Fuzz, Live, ERROR};

impl Fuzz<'_> {
    /// fmi3InstantiateModelExchange into a slot, with right and wrong tokens.
    fn instantiate_model_exchange3(&mut self, slot: usize) {
        let choice = self.input.u8();
        let fmu = fmu_of_choice(choice);
        let token: Option<CString> =
            fmu.map(|fmu| c_string(wmr_tracking::instantiation_token(fmu).as_bytes()));
        let (environment, logger) = self.logger3.logger();
        // SAFETY: live strings or NULL; the environment is the FMI 3.0 host's log, which
        // outlives every slot.
        let c = unsafe {
            ffi::fmi3InstantiateModelExchange(
                c"me".as_ptr(),
                token.as_ref().map_or(null(), |t| t.as_ptr()),
                null(),
                0,
                1,
                environment,
                Some(logger),
            )
        };
        let valid = fmu.is_some_and(|fmu| fmu.has_model_exchange());
        assert_eq!(
            !c.is_null(),
            valid,
            "fmi3InstantiateModelExchange of {fmu:?}"
        );
        if let Some(fmu) = fmu.filter(|_| valid) {
            self.slots[slot] = Some(Live {
                c,
                fmu,
                version: FmiVersion::Fmi3,
                interface: Interface::ModelExchange,
                time: Some(0.0),
                poisoned: Some(false),
                states: Vec::new(),
                forged: false,
            });
        }
    }

    /// One Model Exchange call of either version on a slot (or an FMI 3.0 Model Exchange
    /// instantiation): random states, lengths, NULL arrays, times, value references.
    pub(super) fn model_exchange(&mut self) {
        let Some(i) = self.pick_any() else {
            return;
        };
        if self.slots[i].is_none() {
            self.instantiate_model_exchange3(i);
            return;
        }
        let live = self.slots[i].as_ref().expect("checked");
        let (c, version, interface) = (live.c, live.version, live.interface);
        // SAFETY: a live instance of `version`, used only in this call.
        let me = unsafe { Me::of(c, version) };
        let n = usize::from(self.input.u8() % 7);
        let states: Vec<f64> = (0..n).map(|_| self.input.real()).collect();
        let (name, status) = match self.input.u8() % 12 {
            0 => ("SetTime", me.set_time(self.input.real())),
            1 => ("SetContinuousStates", me.set_states(&states)),
            2 => ("SetContinuousStates(NULL)", me.set_states_null(n)),
            3 => ("GetContinuousStates", me.states(n).0),
            4 => {
                let (status, derivatives) = me.derivatives(n);
                if status == Status::Ok {
                    assert!(derivatives.iter().all(|d| d.is_finite()), "{derivatives:?}");
                }
                ("GetDerivatives", status)
            }
            5 => ("GetNominalsOfContinuousStates", me.nominals(n).0),
            6 => ("GetEventIndicators", me.event_indicators(n)),
            7 => ("EnterEventMode", me.enter_event_mode()),
            8 => ("EnterContinuousTimeMode", me.enter_continuous_time_mode()),
            9 => ("CompletedIntegratorStep", me.completed_integrator_step().0),
            10 => ("UpdateDiscreteStates", me.update_discrete_states().0),
            _ => {
                let unknowns: Vec<u32> = (0..n).map(|_| self.input.vr()).collect();
                let knowns: Vec<u32> = (0..n).map(|_| self.input.vr()).collect();
                let (status, out) = me.directional(&unknowns, &knowns, &states);
                if status == Status::Ok {
                    assert!(out.iter().all(|d| d.is_finite()), "{out:?}");
                }
                ("GetDirectionalDerivative", status)
            }
        };
        let raw = self.done(Some(i), name, status as std::ffi::c_int);
        let directional = name == "GetDirectionalDerivative";
        if interface == Interface::CoSimulation && !directional {
            assert_eq!(raw, ERROR, "{name} on a Co-Simulation instance");
        }
        if let Some(live) = self.live(Some(i)) {
            live.forbidden_when_poisoned(name, raw);
            // The time a Model Exchange instance holds is the importer's, no DoStep applies.
            if interface == Interface::ModelExchange {
                live.time = None;
            }
        }
    }
}
