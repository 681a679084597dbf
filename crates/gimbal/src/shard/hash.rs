//! Hashes of configurations (FNV-1a, to tell runs apart) and of files (SHA-256, to detect edits).

/// A 64-bit FNV-1a hash, for telling configurations apart (not cryptographic: it detects mistakes,
/// not tampering).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    /// A fresh hasher.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Feeds bytes.
    pub(crate) fn update(&mut self, bytes: &[u8]) -> &mut Self {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
        self
    }

    /// Feeds a string followed by a separator byte (so `("ab","c")` and `("a","bc")` differ).
    pub(crate) fn field(&mut self, s: &str) -> &mut Self {
        self.update(s.as_bytes()).update(&[0x1f])
    }

    /// The hash as 16 hex digits.
    pub(crate) fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The hash of a canonical configuration text, as written in manifests: `fnv1a64:` and 16 hex
/// digits. The text should be built from the *resolved* configuration with [`fmt_f64`](crate::float::fmt_f64) numbers.
pub(crate) fn config_hash(kind: &str, canonical: &str) -> String {
    let mut h = Fnv64::new();
    h.field(kind).field(env!("CARGO_PKG_VERSION")).field(canonical);
    format!("fnv1a64:{}", h.hex())
}
/// `sha256:` and the 64 hex digits of the SHA-256 of `bytes`.
pub(crate) fn sha256(bytes: &[u8]) -> String {
    use sha2::Digest;
    let digest = sha2::Sha256::digest(bytes);
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("sha256:{hex}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_separates_fields() {
        assert_ne!(config_hash("a", "bc"), config_hash("ab", "c"));
        assert_eq!(config_hash("sweep", "x"), config_hash("sweep", "x"));
    }
}
