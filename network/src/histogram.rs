//! A fixed-size histogram of nanosecond latencies, for the world's timing statistics.

use swarm_schemas::wire::LatencyStats;

/// A log-linear histogram of nanosecond values, allocated once: values below 64 have a
/// bucket each, larger ones 32 buckets per power of two (relative width 1/32).
#[derive(Debug, Clone)]
pub struct Histogram {
    buckets: Vec<u64>,
    count: u64,
    max: u64,
}

impl Default for Histogram {
    fn default() -> Histogram {
        Histogram::new()
    }
}

impl Histogram {
    const SUB: u32 = 32;
    /// Index of the bucket of `u64::MAX` (shift 63 − 5, top 2 SUB − 1), plus one.
    const LEN: usize = (Self::SUB as usize) * (63 - 5) + 2 * Self::SUB as usize;

    pub fn new() -> Histogram {
        Histogram {
            buckets: vec![0; Self::LEN],
            count: 0,
            max: 0,
        }
    }

    fn index(value: u64) -> usize {
        if value < 2 * u64::from(Self::SUB) {
            return value as usize;
        }
        // value >> shift is in [SUB, 2 SUB).
        let shift = 63 - value.leading_zeros() - Self::SUB.trailing_zeros();
        (Self::SUB * shift) as usize + (value >> shift) as usize
    }

    /// The largest value of bucket `index`.
    fn upper(index: usize) -> u64 {
        if index < 2 * Self::SUB as usize {
            return index as u64;
        }
        let shift = index as u32 / Self::SUB - 1;
        let top = index as u64 - u64::from(Self::SUB * shift);
        ((top + 1) << shift).wrapping_sub(1)
    }

    pub fn record(&mut self, value: u64) {
        self.buckets[Self::index(value)] += 1;
        self.count += 1;
        self.max = self.max.max(value);
    }

    /// The smallest bucket bound with at least `fraction` of the values at or below it,
    /// capped by the exact maximum.
    fn quantile(&self, fraction: f64) -> u64 {
        let rank = ((fraction * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (index, &n) in self.buckets.iter().enumerate() {
            seen += n;
            if seen >= rank {
                return Self::upper(index).min(self.max);
            }
        }
        self.max
    }

    pub fn stats(&self) -> LatencyStats {
        if self.count == 0 {
            return LatencyStats::default();
        }
        LatencyStats {
            count: self.count,
            p50_ns: self.quantile(0.5),
            p99_ns: self.quantile(0.99),
            max_ns: self.max,
        }
    }
}

#[cfg(test)]
mod tests;
