//! A follower's inbox for its leader's beacons (thesis §4.5/§4.6: the follower's reference
//! is built from its leader's state).
//!
//! Which beacon a step uses: the newest one from before the step's tick. A leader sends
//! its beacon of tick n to the world after its step n; the world's scheduler delivers
//! the beacons of tick n with frame n + 1, so at step n + 1 the follower has beacon n, in
//! every run and in the in-process runner alike, which is what bit-for-bit reproducible
//! lockstep needs. The cost is one control period of delay, which the follower's
//! prediction over the beacon's age (module `reference_follower`) takes out. A link model
//! that delays beacons further only changes which ones have arrived.

use swarm_schemas::wire::Beacon;

/// The two newest beacons received: enough, since a leader is at most one tick ahead of
/// its follower in lockstep.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BeaconInbox {
    newest: Option<Beacon>,
    previous: Option<Beacon>,
}

impl BeaconInbox {
    /// Takes a beacon in, in any arrival order; repeats and older ones are dropped.
    pub fn offer(&mut self, beacon: Beacon) {
        match self.newest {
            Some(n) if beacon.tick <= n.tick => {
                if beacon.tick < n.tick && self.previous.is_none_or(|p| beacon.tick > p.tick) {
                    self.previous = Some(beacon);
                }
            }
            _ => {
                self.previous = self.newest;
                self.newest = Some(beacon);
            }
        }
    }

    /// The newest beacon from before `tick`.
    pub fn before(&self, tick: u64) -> Option<&Beacon> {
        [&self.newest, &self.previous]
            .into_iter()
            .flatten()
            .find(|b| b.tick < tick)
    }
}

#[cfg(test)]
mod tests;
