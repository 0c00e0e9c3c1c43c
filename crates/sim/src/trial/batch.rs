//! Trials in parallel on rayon's pool: [`run_trials`], and the one batch loop
//! ([`par_trials`]) that it and the replays (`crate::replay`) share.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::{Incoming, TrialError, TrialRecord, TrialSetup, run_trial, run_trial_on};
use crate::remote::ControllerChoice;

/// Runs `run(i, &items[i])` for every item in parallel on rayon's pool; `progress` is called
/// with the number of trials done after each one. Results are in item order.
pub(crate) fn par_trials<T: Sync, R: Send>(
    items: &[T],
    progress: &(dyn Fn(usize) + Sync),
    run: impl Fn(u64, &T) -> R + Sync,
) -> Vec<R> {
    let done = AtomicUsize::new(0);
    items
        .par_iter()
        .enumerate()
        .map(|(i, item)| {
            let r = run(i as u64, item);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            r
        })
        .collect()
}

/// Runs `incoming.len()` trials (trial `i` with `incoming[i]`) in parallel on rayon's pool;
/// `progress` is called after each trial. Results are in trial order.
pub fn run_trials(
    setup: &TrialSetup,
    seed: u64,
    incoming: &[Incoming],
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Result<TrialRecord, TrialError>> {
    run_trials_from(setup, seed, 0, incoming, progress)
}

/// [`run_trials`] for a slice of a run that starts at trial `first_index`: trial
/// `first_index + i` with `incoming[i]` (its seed `trial_seed(seed, first_index + i)`), so a
/// run split into consecutive slices gives the same records as in one call.
pub fn run_trials_from(
    setup: &TrialSetup,
    seed: u64,
    first_index: u64,
    incoming: &[Incoming],
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Result<TrialRecord, TrialError>> {
    par_trials(incoming, progress, |i, inc| {
        run_trial(setup, seed, first_index + i, inc)
    })
}

/// [`run_trials_from`] with the chosen controller (`crate::remote`): with QEMU, one
/// emulator per trial.
pub fn run_trials_on(
    setup: &TrialSetup,
    seed: u64,
    first_index: u64,
    incoming: &[Incoming],
    choice: &ControllerChoice,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Result<TrialRecord, TrialError>> {
    par_trials(incoming, progress, |i, inc| {
        run_trial_on(setup, seed, first_index + i, inc, choice)
    })
}
