//! Messages the network layer has accepted and not yet delivered, each due at a simulated
//! time. Taken in order of due time, then of sending, so that equal times keep the order
//! the messages were sent in and a run repeats exactly.

/// One message on its way.
#[derive(Debug, Clone, Copy)]
struct Entry<T> {
    due_ns: u64,
    seq: u64,
    sent_ns: u64,
    message: T,
}

/// The messages of one channel in flight; no allocation once it has held its most.
#[derive(Debug)]
pub struct InFlight<T> {
    entries: Vec<Entry<T>>,
    due: Vec<Entry<T>>,
    seq: u64,
}

impl<T: Copy> InFlight<T> {
    pub fn with_capacity(capacity: usize) -> InFlight<T> {
        InFlight {
            entries: Vec::with_capacity(capacity),
            due: Vec::with_capacity(capacity),
            seq: 0,
        }
    }

    /// `message`, sent at `sent_ns`, is to arrive at `due_ns`.
    pub fn push(&mut self, due_ns: u64, sent_ns: u64, message: T) {
        self.entries.push(Entry {
            due_ns,
            seq: self.seq,
            sent_ns,
            message,
        });
        self.seq += 1;
    }

    /// Moves every message due by `now_ns` out, in delivery order; `each` gets its
    /// sending time and the message.
    pub fn take_due<E>(
        &mut self,
        now_ns: u64,
        mut each: impl FnMut(u64, T) -> Result<(), E>,
    ) -> Result<(), E> {
        let mut i = 0;
        while i < self.entries.len() {
            if self.entries[i].due_ns <= now_ns {
                self.due.push(self.entries.swap_remove(i));
            } else {
                i += 1;
            }
        }
        // Unique keys: the unstable sort is deterministic and does not allocate.
        self.due.sort_unstable_by_key(|e| (e.due_ns, e.seq));
        let result = self.due.iter().try_for_each(|e| each(e.sent_ns, e.message));
        self.due.clear();
        result
    }

    /// When the next message is due, if one is in flight.
    pub fn next_due_ns(&self) -> Option<u64> {
        self.entries.iter().map(|e| e.due_ns).min()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_come_out_by_due_time_then_by_sending_order() {
        let mut q = InFlight::with_capacity(4);
        q.push(30, 0, 'c');
        q.push(10, 1, 'a');
        q.push(30, 2, 'd');
        q.push(10, 3, 'b');
        q.push(50, 4, 'e');
        let mut out = Vec::new();
        q.take_due::<()>(30, |sent, m| {
            out.push((sent, m));
            Ok(())
        })
        .unwrap();
        assert_eq!(out, [(1, 'a'), (3, 'b'), (0, 'c'), (2, 'd')]);
        assert_eq!(q.next_due_ns(), Some(50));
    }
}
