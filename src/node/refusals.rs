//! What the DDS layer refused on the receive path, as the node's log reports it.
//!
//! The vendored rustdds drops a submessage whose sizes, counts or ranges are beyond what this
//! participant can legitimately receive (`vendor/rustdds/PATCHES.md`, patch 12) and counts it
//! by kind; this turns the counts into one log line a period, naming how many of each kind
//! arrived since the last line, so that a hostile stream costs a line a second, not one a
//! datagram.

/// The largest sample, in bytes, that the node's readers reassemble from fragments. The
/// largest request the node can legitimately receive is a `set_parameters` of every parameter
/// (about 40, each a name and a value of a few dozen bytes: a few kilobytes); rclpy's
/// `describe_parameters` and `get_type_description` requests are smaller still. 1 MiB leaves
/// two orders of magnitude for clients that send more than they need, and bounds what one
/// hostile writer can make the node hold.
pub const MAX_RECEIVED_SAMPLE_SIZE: usize = 1024 * 1024;

/// The counts of the last report.
#[derive(Debug, Default)]
pub struct RefusalReport {
    last: Vec<u64>,
}

impl RefusalReport {
    /// A line naming what was refused since the last call, if anything was.
    pub fn since_last(&mut self) -> Option<String> {
        let now = rustdds::received_refusals();
        if self.last.len() != now.len() {
            self.last = vec![0; now.len()];
        }
        let mut parts = Vec::new();
        let mut total = 0;
        for ((kind, count), last) in now.iter().zip(self.last.iter_mut()) {
            if *count > *last {
                parts.push(format!("{} {kind}", count - *last));
                total += count - *last;
                *last = *count;
            }
        }
        (total > 0).then(|| {
            format!(
                "refused {total} RTPS submessage{} from the network: {} (sizes, fragment numbers \
                 or sequence ranges beyond what this node can receive; dropped, the node goes on)",
                if total == 1 { "" } else { "s" },
                parts.join(", ")
            )
        })
    }
}
