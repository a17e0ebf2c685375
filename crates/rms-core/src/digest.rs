//! A run's fingerprint: a 64-bit digest of every sample's CSV row (the first 45 columns of
//! `rmsim run`: pose, rates, commanded values, link and motor states, torques, deflections, flags,
//! scale factors, energy) and of the final state's numbers ([`SimState::bits`]), so that two
//! runs (natively and in WebAssembly, or before and after a change) are compared bit for
//! bit in those numbers by one number each.

use crate::sim::{SimState, Telemetry};

/// FNV-1a, 64 bits: simple, fixed and the same on every target.
#[derive(Debug, Clone, Copy)]
pub struct RunDigest(u64);

impl Default for RunDigest {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl RunDigest {
    fn bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Takes a sample: its CSV row's first [`crate::csv::DIGEST_COLUMNS`] columns, whose
    /// numbers are written in the shortest form that reads back to the same bits, so every
    /// bit of those columns counts. The governor's scale is left out of the row; where the
    /// governor is on, it is in the final state's numbers.
    pub fn push(&mut self, s: &Telemetry) {
        let columns = &crate::csv::COLUMNS[..crate::csv::DIGEST_COLUMNS];
        self.bytes(crate::csv::row_of(s, columns).as_bytes());
        self.bytes(b"\n");
    }

    /// The digest of the samples taken and the final `state` (every number's bits).
    pub fn finish(mut self, state: &SimState) -> u64 {
        for b in state.bits() {
            self.bytes(&b.to_le_bytes());
        }
        self.0
    }
}
