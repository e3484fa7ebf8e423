//! Messages the network layer has accepted and not yet delivered, each due at a simulated
//! time. Taken in order of due time, then of sending, so that equal times keep the order
//! the messages were sent in and a run repeats exactly.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// One message on its way.
#[derive(Debug, Clone, Copy)]
struct Entry<T> {
    due_ns: u64,
    seq: u64,
    sent_ns: u64,
    message: T,
}

// Ordered by (due time, sending order) alone: the keys are unique, so the order is total
// and the heap's is deterministic.
impl<T> PartialEq for Entry<T> {
    fn eq(&self, other: &Self) -> bool {
        (self.due_ns, self.seq) == (other.due_ns, other.seq)
    }
}

impl<T> Eq for Entry<T> {}

impl<T> PartialOrd for Entry<T> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl<T> Ord for Entry<T> {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.due_ns, self.seq).cmp(&(other.due_ns, other.seq))
    }
}

/// The messages of one channel in flight, soonest first (a heap: a state channel may hold
/// thousands); no allocation once it has held its most.
#[derive(Debug)]
pub struct InFlight<T> {
    entries: BinaryHeap<Reverse<Entry<T>>>,
    seq: u64,
}

impl<T: Copy> InFlight<T> {
    pub fn with_capacity(capacity: usize) -> InFlight<T> {
        InFlight {
            entries: BinaryHeap::with_capacity(capacity),
            seq: 0,
        }
    }

    /// `message`, sent at `sent_ns`, is to arrive at `due_ns`.
    pub fn push(&mut self, due_ns: u64, sent_ns: u64, message: T) {
        self.entries.push(Reverse(Entry {
            due_ns,
            seq: self.seq,
            sent_ns,
            message,
        }));
        self.seq += 1;
    }

    /// Moves every message due by `now_ns` out, in delivery order; `each` gets its
    /// sending time and the message. On an error the rest stay in flight.
    pub fn take_due<E>(
        &mut self,
        now_ns: u64,
        mut each: impl FnMut(u64, T) -> Result<(), E>,
    ) -> Result<(), E> {
        while let Some(Reverse(next)) = self.entries.peek()
            && next.due_ns <= now_ns
        {
            let (sent_ns, message) = (next.sent_ns, next.message);
            self.entries.pop();
            each(sent_ns, message)?;
        }
        Ok(())
    }

    /// When the next message is due, if one is in flight.
    pub fn next_due_ns(&self) -> Option<u64> {
        self.entries.peek().map(|Reverse(e)| e.due_ns)
    }
}

#[cfg(test)]
mod tests;
