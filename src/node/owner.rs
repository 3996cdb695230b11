//! The node's parameters, owned once. Parameter sets (the parameter services), commands that
//! change the excitation, and the recording controller all read and write this one copy, each
//! change a whole validated set under its lock. From it, and never the reverse, the
//! simulation thread gets each change whole ([`super::runner::Command::Parameters`] and the
//! commands), and ros2-client's store (what `/parameter_events` announce and a
//! `list_parameters` lists) is brought in line by the node's main loop whenever
//! [`ParameterOwner::changed`] fires.

use crate::settings::Configuration;
use std::sync::{Mutex, MutexGuard};
use tokio::sync::Notify;

/// The one owner of a node's parameters.
#[derive(Debug, Default)]
pub struct ParameterOwner {
    params: Mutex<Configuration>,
    changed: Notify,
}

impl ParameterOwner {
    /// Owns `p` (validated).
    pub fn new(p: Configuration) -> Self {
        Self {
            params: Mutex::new(p),
            changed: Notify::new(),
        }
    }

    /// The parameters, locked to read. A lock poisoned by a panic elsewhere is taken as it
    /// is, not replaced by the defaults: every write stores a whole validated set, so what it
    /// holds is always a valid configuration.
    pub fn lock(&self) -> MutexGuard<'_, Configuration> {
        self.params
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// A copy of the current parameters.
    pub fn current(&self) -> Configuration {
        self.lock().clone()
    }

    /// Changes the parameters with `f` under the lock: `f` gets the current set and either
    /// replaces it (returning `Ok`) or refuses (`Err`, the set left as it was). A change wakes
    /// [`Self::changed`].
    pub fn update<R, E>(&self, f: impl FnOnce(&mut Configuration) -> Result<R, E>) -> Result<R, E> {
        let mut p = self.lock();
        let before = p.clone();
        let mut next = before.clone();
        let r = f(&mut next)?;
        if next != before {
            *p = next;
            drop(p);
            self.changed.notify_one();
        }
        Ok(r)
    }

    /// Resolves after a change (one waiter: the node's main loop, which mirrors the
    /// parameters into ros2-client's store).
    pub async fn changed(&self) {
        self.changed.notified().await
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A refused change leaves the parameters as they were and wakes nobody; an accepted one
    /// replaces them whole and wakes the mirror once.
    #[test]
    fn a_refused_change_changes_nothing() {
        let owner = ParameterOwner::new(Configuration::default());
        let r: Result<(), &str> = owner.update(|p| {
            p.physics.blade.damping = 7.0;
            Err("refused")
        });
        assert_eq!(r, Err("refused"));
        assert_eq!(owner.current(), Configuration::default());
        let rt = tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap();
        // Whether a wake-up is waiting: `changed` is polled first, and resolves at once if so.
        let woken = |owner: &ParameterOwner| {
            rt.block_on(async {
                tokio::select! {
                    biased;
                    _ = owner.changed() => true,
                    _ = std::future::ready(()) => false,
                }
            })
        };
        assert!(!woken(&owner), "a refusal wakes the mirror");
        owner
            .update(|p| {
                p.physics.blade.damping = 7.0;
                Ok::<(), ()>(())
            })
            .unwrap();
        assert_eq!(owner.current().physics.blade.damping, 7.0);
        assert!(woken(&owner), "a change wakes the mirror");
    }
}
