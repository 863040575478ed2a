//! The one evaluation loop: any [`Controller`] on any [`Plant`] for a number of control periods ([`run_controller`]).
//!
//! The observation the controller sees is the caller's (a closure of the sample and the plant's state), so a task
//! evaluates its fixed controllers and a learner's greedy policy (a [`crate::Policy`]) by the same loop.

use control_traits::{Controller, Plant};

use crate::StepError;

/// A [`StepError`] of [`run_controller`] at sample `sample`.
#[derive(Debug, thiserror::Error)]
#[error("at sample {sample}: {error}")]
pub struct RunError<PE, CE> {
    /// The sample k at which the step failed.
    pub sample: usize,
    /// What failed.
    #[source]
    pub error: StepError<PE, CE>,
}

/// Runs `controller` on `plant` for `periods` control periods from `state`.
///
/// At each sample k = 0 … `periods` the observation is `observe(k, &state)`; for k < `periods` the controller's
/// input is held for one period. `record(k, &observation, input)` sees every sample (`input` is `None` on the last).
///
/// # Errors
/// [`RunError`] naming the sample; `state` is then the plant's state after the failure.
pub fn run_controller<P, O, C>(
    plant: &P,
    state: &mut P::State,
    periods: usize,
    controller: &mut C,
    mut observe: impl FnMut(usize, &P::State) -> O,
    mut record: impl FnMut(usize, &O, Option<&P::Input>),
) -> Result<(), RunError<P::Error, C::Error>>
where
    P: Plant,
    C: Controller<O, Action = P::Input>,
{
    for k in 0..=periods {
        let observation = observe(k, state);
        if k == periods {
            record(k, &observation, None);
            break;
        }
        let fail = |error| RunError { sample: k, error };
        let input = controller
            .act(&observation)
            .map_err(|e| fail(StepError::Controller(e)))?;
        record(k, &observation, Some(&input));
        plant
            .step(state, input)
            .map_err(|e| fail(StepError::Plant(e)))?;
    }
    Ok(())
}
