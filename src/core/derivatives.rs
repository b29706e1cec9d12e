//! Directional and adjoint derivatives (fmi2GetDirectionalDerivative,
//! fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative) of an FMU with continuous states
//! (WmrPlant): the analytic Jacobian of its derivatives and outputs with respect to its
//! continuous states and inputs, the same in Model Exchange and Co-Simulation.
#![forbid(unsafe_code)]

use super::instance::Instance;
use super::status::{error, FmiResult};
use super::FmiVersion;
use crate::variables::{derivatives, row, table, variable, Causality, Var};

/// What a Jacobian entry's row or column is.
#[derive(Clone, Copy)]
enum Unknown {
    /// The derivative of the `k`-th state: row `k` of the rates' Jacobian.
    Rate(usize),
    /// The `k`-th state as an output: the identity.
    State(usize),
}

impl Instance {
    /// The knowns: the continuous states, then the inputs, in table order (the columns of
    /// the run's Jacobian).
    fn knowns(&self) -> Vec<Var> {
        let fmu = self.fmu();
        derivatives(fmu)
            .map(|(_, state)| state)
            .chain(
                table(fmu)
                    .filter(|v| v.causality == Causality::Input)
                    .map(|v| v.var),
            )
            .collect()
    }

    fn known_column(&self, knowns: &[Var], vr: u32) -> FmiResult<usize> {
        match knowns.iter().position(|k| *k as u32 == vr) {
            Some(column) => Ok(column),
            None => error(format!(
                "value reference {vr}{} is not a known of the Jacobian; the knowns are {}",
                named(vr),
                names(knowns)
            )),
        }
    }

    fn unknown_row(&self, vr: u32) -> FmiResult<Unknown> {
        let fmu = self.fmu();
        for (k, (derivative, state)) in derivatives(fmu).enumerate() {
            if derivative.var as u32 == vr {
                return Ok(Unknown::Rate(k));
            }
            if state as u32 == vr {
                return Ok(Unknown::State(k));
            }
        }
        let unknowns: Vec<Var> = derivatives(fmu)
            .flat_map(|(d, state)| [d.var, state])
            .collect();
        error(format!(
            "value reference {vr}{} is not an unknown of the Jacobian; the unknowns are {}",
            named(vr),
            names(&unknowns)
        ))
    }

    /// The Jacobian entries `∂unknowns[i] / ∂knowns[j]`, row-major, after every value
    /// reference was checked.
    fn jacobian(&mut self, unknowns: &[u32], known_vrs: &[u32]) -> FmiResult<Vec<f64>> {
        let Some(rates) = self.simulation()?.jacobian() else {
            let flag = match self.version() {
                FmiVersion::Fmi2 => "providesDirectionalDerivative = false",
                FmiVersion::Fmi3 => "providesDirectionalDerivatives = false",
            };
            return self.unsupported(flag).map(|()| Vec::new());
        };
        let knowns = self.knowns();
        let columns = known_vrs
            .iter()
            .map(|vr| self.known_column(&knowns, *vr))
            .collect::<FmiResult<Vec<usize>>>()?;
        let rows = unknowns
            .iter()
            .map(|vr| self.unknown_row(*vr))
            .collect::<FmiResult<Vec<Unknown>>>()?;
        debug_assert_eq!(rates[0].len(), knowns.len(), "columns: states, then inputs");
        let mut entries = Vec::with_capacity(rows.len() * columns.len());
        for unknown in &rows {
            for &column in &columns {
                entries.push(match *unknown {
                    Unknown::Rate(k) => rates[k][column],
                    Unknown::State(k) => f64::from(u8::from(k == column)),
                });
            }
        }
        Ok(entries)
    }

    /// The directional derivative `sensitivity = J · seed` of `unknowns` with respect to
    /// `knowns` (fmi2GetDirectionalDerivative, fmi3GetDirectionalDerivative).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> FmiResult {
        self.product(unknowns, knowns, seed, sensitivity, false)
    }

    /// The adjoint derivative `sensitivity = seedᵀ · J` (fmi3GetAdjointDerivative): `seed`
    /// has one value per unknown, `sensitivity` one per known.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> FmiResult {
        self.product(unknowns, knowns, seed, sensitivity, true)
    }

    /// `J · seed`, or with `adjoint` `seedᵀ · J`, into `sensitivity`.
    fn product(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
        adjoint: bool,
    ) -> FmiResult {
        finite(seed)?;
        let j = self.jacobian(unknowns, knowns)?;
        let entry = |i: usize, k: usize| j[i * knowns.len() + k];
        for (at, out) in sensitivity.iter_mut().enumerate() {
            *out = if adjoint {
                (0..unknowns.len()).map(|i| seed[i] * entry(i, at)).sum()
            } else {
                (0..knowns.len()).map(|k| entry(at, k) * seed[k]).sum()
            };
        }
        Ok(())
    }
}

fn finite(seed: &[f64]) -> FmiResult {
    match seed.iter().position(|x| !x.is_finite()) {
        Some(i) => error(format!("seed[{i}] = {} is not finite", seed[i])),
        None => Ok(()),
    }
}

/// " (name)" of a value reference, if it is one.
fn named(vr: u32) -> String {
    variable(vr).map_or_else(String::new, |v| format!(" ({})", v.name))
}

fn names(vars: &[Var]) -> String {
    let names: Vec<&str> = vars.iter().map(|v| row(*v).name).collect();
    names.join(", ")
}
