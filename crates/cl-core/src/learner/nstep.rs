//! n-step targets (ours, `target.steps` > 1): the transitions of the last n − 1 steps wait until n rewards are
//! known, then the oldest learns r₀ + γ r₁ + … + γⁿ⁻¹ rₙ₋₁ + γⁿ · max over actions of the winners' q n steps later.
//! With Watkins's correction (`target.watkins`) an exploratory action closes the waiting transitions first, so no
//! return runs through it.

use std::collections::VecDeque;

use rand::Rng;

use super::Learner;
use super::winners::{dispersion_upper, winners};
use crate::LearnError;
use crate::config::TargetSteps;

/// One transition whose n-step target is not complete yet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Waiting {
    /// The situation's key.
    pub key: u64,
    /// The action executed.
    pub action: u16,
    /// The reward received.
    pub reward: f64,
}

/// The transitions waiting for their n-step targets, oldest first, and where the newest one ended.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Pending {
    /// At most n − 1 transitions, oldest first.
    pub items: VecDeque<Waiting>,
    /// The next situation's key of the newest item (meaningful while `items` is not empty).
    pub end: u64,
}

impl Learner {
    /// One learning step with n-step targets; whether the learning clock was advanced (by an update).
    ///
    /// A transition that does not start where the previous one ended (`situation` is not the last `next`) first
    /// closes the waiting trajectory: each waiting transition learns its truncated target, bootstrapped on the
    /// winners of the last `next`. So does, with Watkins's correction, a transition whose action is exploratory
    /// ([`Learner::exploratory`]). A terminal transition closes it with no bootstrap.
    ///
    /// # Errors
    ///
    /// [`LearnError::Overflow`]. The waiting transitions learned before the error stay learned.
    pub(super) fn step_n<R: Rng + ?Sized>(
        &mut self,
        pending: &mut Pending,
        key: u64,
        a: u16,
        reward: f64,
        next_key: Option<u64>,
        rng: &mut R,
    ) -> Result<bool, LearnError> {
        let mut ticked = false;
        if !pending.items.is_empty()
            && (pending.end != key
                || (matches!(self.config.params.target.steps, TargetSteps::Watkins { .. })
                    && self.exploratory(key, a)))
        {
            let end = pending.end;
            self.close(pending, Some(end), &mut ticked, rng)?;
        }
        let newest = Waiting {
            key,
            action: a,
            reward,
        };
        let Some(next) = next_key else {
            pending.items.push_back(newest);
            self.close(pending, None, &mut ticked, rng)?;
            return Ok(ticked);
        };
        let last = self.target(reward, next, rng);
        if pending.items.len() + 1 < self.config.params.target.steps.n() as usize {
            if !last.is_finite() {
                return Err(LearnError::Overflow {
                    reward,
                    target: last,
                });
            }
        } else {
            // The oldest waiting transition's target: its rewards and those after it, then `last` n − 1 steps on.
            let gamma = self.config.params.target.gamma;
            let target = pending
                .items
                .iter()
                .rev()
                .fold(last, |g, w| w.reward + gamma * g);
            let oldest = pending.items[0];
            if !target.is_finite() {
                return Err(LearnError::Overflow {
                    reward: oldest.reward,
                    target,
                });
            }
            self.learn_at(
                oldest.key,
                oldest.action,
                oldest.reward,
                target,
                Some(next),
                true,
                rng,
            )?;
            ticked = true;
            pending.items.pop_front();
        }
        pending.items.push_back(newest);
        pending.end = next;
        Ok(ticked)
    }

    /// Whether action `a` is exploratory in the situation `key` under the current rules (those the action was
    /// selected with): its deterministic winner's q (the winners of the target, each dispersion at its upper 95 %
    /// bound) is below the best action's. With no winner of any action, no action is exploratory. Draws nothing.
    fn exploratory(&mut self, key: u64, a: u16) -> bool {
        self.refresh_active(key);
        self.list_active();
        let mut cands = std::mem::take(&mut self.scratch.cands);
        winners(
            &self.store,
            &self.cache.active,
            &self.config.params.selection,
            self.all_detectors,
            &mut cands,
            &mut self.scratch.comp,
            &mut dispersion_upper,
        );
        let best = cands
            .iter()
            .map(|c| self.value(c, 0.0))
            .fold(f64::NEG_INFINITY, f64::max);
        let own = self.value(&cands[usize::from(a)], 0.0);
        self.scratch.cands = cands;
        own < best
    }

    /// Learns every waiting transition, oldest first, with its truncated target: its reward and those after it,
    /// discounted, bootstrapped on the winners of `end` (`None`: no bootstrap, the trajectory ended in a terminal
    /// state). The targets are computed once, before any update.
    fn close<R: Rng + ?Sized>(
        &mut self,
        pending: &mut Pending,
        end: Option<u64>,
        ticked: &mut bool,
        rng: &mut R,
    ) -> Result<(), LearnError> {
        let Some(newest) = pending.items.back().copied() else {
            return Ok(());
        };
        let last = match end {
            Some(end) => self.target(newest.reward, end, rng),
            None => newest.reward,
        };
        // Its classification would be handed over only with the last update; the next `select` classifies afresh.
        self.cache.classified = false;
        let gamma = self.config.params.target.gamma;
        let mut targets = Vec::with_capacity(pending.items.len());
        targets.push(last);
        for w in pending.items.iter().rev().skip(1) {
            targets.push(w.reward + gamma * targets[targets.len() - 1]);
        }
        targets.reverse();
        while let Some(w) = pending.items.front().copied() {
            let target = targets[targets.len() - pending.items.len()];
            if !target.is_finite() {
                return Err(LearnError::Overflow {
                    reward: w.reward,
                    target,
                });
            }
            self.learn_at(w.key, w.action, w.reward, target, None, !*ticked, rng)?;
            *ticked = true;
            pending.items.pop_front();
        }
        Ok(())
    }
}
