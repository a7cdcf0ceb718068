//! The evaluator: one model's forward runs through the cache, each recorded.

use super::cache::{round_param, RunCache};
use super::forward::{FlowModel, Forward, ForwardError};
use super::outcome::{InverseError, RunRecord};

/// Runs one model through the cache and records what it did.
pub(super) struct Evaluator<'a> {
    pub(super) model: &'a dyn FlowModel,
    pub(super) key: String,
    pub(super) cache: &'a RunCache,
    pub(super) pass: usize,
    pub(super) runs: &'a mut Vec<RunRecord>,
}

impl Evaluator<'_> {
    pub(super) fn eval(
        &mut self,
        tau: f64,
        eta: f64,
        purpose: &str,
    ) -> Result<Forward, InverseError> {
        let (tau, eta) = (round_param(tau), round_param(eta));
        let (f, cached) = match self.cache.get(&self.key, tau, eta) {
            Some(f) => (f, true),
            None => {
                let f = self.model.run(tau, eta)?;
                if !(f.spread_m.is_finite() && f.spread_m > 0.0) {
                    return Err(ForwardError::BadSpread {
                        tau_y_pa: tau,
                        eta_pa_s: eta,
                        spread_m: f.spread_m,
                    }
                    .into());
                }
                self.cache
                    .put(&self.key, tau, eta, &f)
                    .map_err(ForwardError::from)?;
                (f, false)
            }
        };
        self.runs.push(RunRecord {
            pass: self.pass,
            particle_size_m: self.model.particle_size_m(),
            purpose: purpose.to_string(),
            tau_y_pa: tau,
            eta_pa_s: eta,
            forward: f.clone(),
            cached,
        });
        Ok(f)
    }
}
