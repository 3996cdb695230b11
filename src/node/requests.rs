//! Counting the service requests the node could not answer. A request reader keeps the last
//! [`REQUEST_DEPTH`] requests (rmw keeps 10); a client that sends faster than the node answers
//! loses the oldest, in its writer or in the node's reader, and the node's queue behind the
//! reader refuses more when it is full. Neither loss can be answered, so both are counted: the
//! first from the gaps in each client's request sequence numbers, which are consecutive, the
//! second directly. Pure: the serving task feeds it and logs its report.

use std::collections::{HashMap, VecDeque};
use std::hash::Hash;

/// History depth of the node's service request readers.
pub const REQUEST_DEPTH: usize = 100;

/// Clients whose sequence numbers are followed; the oldest is forgotten beyond.
pub const MAX_CLIENTS: usize = 256;

/// A jump in a client's sequence numbers larger than this is not a loss but a client that
/// numbers otherwise (a restart, or a client-assigned number that is not a counter).
pub const MAX_GAP: i64 = 1_000_000;

/// Requests of one service that were received, answered and lost.
#[derive(Debug)]
pub struct RequestCounter<K> {
    last: HashMap<K, i64>,
    order: VecDeque<K>,
    /// Requests received.
    pub received: u64,
    /// Requests lost before the node read them (gaps in sequence numbers).
    pub lost_unread: u64,
    /// Requests read but refused because the node's queue was full.
    pub refused_full: u64,
    reported: (u64, u64),
}

impl<K: Hash + Eq + Clone> Default for RequestCounter<K> {
    fn default() -> Self {
        Self {
            last: HashMap::new(),
            order: VecDeque::new(),
            received: 0,
            lost_unread: 0,
            refused_full: 0,
            reported: (0, 0),
        }
    }
}

impl<K: Hash + Eq + Clone> RequestCounter<K> {
    /// A request from `client` with sequence number `seq` was read.
    pub fn received(&mut self, client: &K, seq: i64) {
        self.received += 1;
        match self.last.get_mut(client) {
            Some(last) => {
                let gap = seq - *last - 1;
                if (1..=MAX_GAP).contains(&gap) {
                    self.lost_unread += gap as u64;
                }
                *last = (*last).max(seq);
            }
            None => {
                if self.order.len() >= MAX_CLIENTS
                    && let Some(old) = self.order.pop_front()
                {
                    self.last.remove(&old);
                }
                self.order.push_back(client.clone());
                self.last.insert(client.clone(), seq);
            }
        }
    }

    /// A request was read but the queue behind the reader was full.
    pub fn refused(&mut self) {
        self.refused_full += 1;
    }

    /// A line for `/rosout` if requests were lost since the last report.
    pub fn report(&mut self, service: &str) -> Option<String> {
        let now = (self.lost_unread, self.refused_full);
        if now == self.reported {
            return None;
        }
        let (lost, refused) = (now.0 - self.reported.0, now.1 - self.reported.1);
        self.reported = now;
        Some(format!(
            "{service}: {} requests not answered since the last report ({lost} lost before they \
             were read: the request queue keeps the last {REQUEST_DEPTH}; {refused} refused: the \
             node's queue was full); so far {} received, {} not answered",
            lost + refused,
            self.received,
            now.0 + now.1
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_in_a_clients_sequence_are_lost_requests() {
        let mut c = RequestCounter::default();
        for seq in [1, 2, 3, 7, 8, 20] {
            c.received(&"a", seq);
        }
        // A second client, its own numbering; a repeat or an older number is no loss.
        for seq in [100, 101, 101, 50, 104] {
            c.received(&"b", seq);
        }
        assert_eq!(c.received, 11);
        assert_eq!(c.lost_unread, 3 + 11 + 2);
        // A jump beyond MAX_GAP is another numbering, not a loss.
        c.received(&"a", 20 + MAX_GAP + 2);
        assert_eq!(c.lost_unread, 16);
        c.refused();
        let r = c.report("/pause").unwrap();
        assert!(
            r.contains("17 requests not answered")
                && r.contains("so far 12 received, 17 not answered"),
            "{r}"
        );
        assert_eq!(c.report("/pause"), None);
    }

    #[test]
    fn clients_followed_are_bounded() {
        let mut c = RequestCounter::default();
        for k in 0..(MAX_CLIENTS as i64 * 4) {
            c.received(&k, 1);
        }
        assert_eq!(c.last.len(), MAX_CLIENTS);
        assert_eq!(c.order.len(), MAX_CLIENTS);
    }
}
