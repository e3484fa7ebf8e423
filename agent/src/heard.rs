//! What an agent has heard over the network layer's state channels: the newest state of
//! itself and of each other vehicle, with when it was measured. Deliveries may come late,
//! bunched or out of order; an older one than the state held is dropped.

use swarm_schemas::wire::{StateDelivery, VehicleState};

/// The newest state per sender, for one agent.
#[derive(Debug, Clone, PartialEq)]
pub struct Heard {
    id: u32,
    own: Option<StateDelivery>,
    /// By sender id; the agent's own entry stays `None`.
    others: Vec<Option<StateDelivery>>,
    /// A neighbour's state older than this is no longer perceived, ns.
    timeout_ns: u64,
}

impl Heard {
    /// The store of agent `id` in a fleet of `count`; neighbours are forgotten once their
    /// newest state is older than `timeout_s`.
    pub fn new(id: u32, count: usize, timeout_s: f64) -> Heard {
        Heard {
            id,
            own: None,
            others: vec![None; count],
            timeout_ns: (timeout_s * 1e9).round() as u64,
        }
    }

    /// Takes in a delivered state, keeping it if it is newer than the one held.
    pub fn offer(&mut self, delivery: StateDelivery) {
        let held = if delivery.state.id == self.id {
            &mut self.own
        } else {
            match self.others.get_mut(delivery.state.id as usize) {
                Some(slot) => slot,
                None => return,
            }
        };
        if held.is_none_or(|h| h.sent_ns < delivery.sent_ns) {
            *held = Some(delivery);
        }
    }

    /// Before the first delivery, the vehicle knows where it starts (the scenario says
    /// so): `state`, measured at `at_ns`, if no own state is held yet.
    pub fn know_start(&mut self, state: &VehicleState, at_ns: u64) {
        if self.own.is_none() && state.id == self.id {
            self.own = Some(StateDelivery {
                sent_ns: at_ns,
                state: *state,
            });
        }
    }

    /// The newest own state, however old.
    pub fn own(&self) -> Option<&StateDelivery> {
        self.own.as_ref()
    }

    /// The other vehicles' newest states that are at most the timeout old at `now_ns`, in
    /// id order.
    pub fn neighbours(&self, now_ns: u64) -> impl Iterator<Item = &StateDelivery> {
        self.others
            .iter()
            .flatten()
            .filter(move |d| now_ns.saturating_sub(d.sent_ns) <= self.timeout_ns)
    }
}

#[cfg(test)]
mod tests;
