//! FNV-1a, 64 bits: the CLI's one hash (a sweep's spec and scenario identity, a manifest's file
//! contents), a check against accidents, not an adversary.

/// The offset basis: the hash of no bytes, where every hash starts.
pub const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// The FNV prime.
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// The hash `h` carried on over `bytes` (start from [`OFFSET`]; chunks give the hash of their
/// concatenation).
pub fn fnv1a(h: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}
