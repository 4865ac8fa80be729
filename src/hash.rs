//! The hasher of the crate's own hash maps.

/// A fast hash for keys the crate makes itself (points, vertex ids, cells): a multiply
/// and a rotate per word, as rustc's FxHash. The keys are not adversarial, and nothing
/// that uses it depends on hash order (figures are byte-for-byte reproducible).
#[derive(Clone, Copy, Default)]
pub(crate) struct FastHash;

impl std::hash::BuildHasher for FastHash {
    type Hasher = FastHasher;

    fn build_hasher(&self) -> FastHasher {
        FastHasher(0)
    }
}

/// The state of [`FastHash`].
pub(crate) struct FastHasher(u64);

impl FastHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl std::hash::Hasher for FastHasher {
    /// The state rotated so that its best-mixed bits, the high ones, pick the bucket: a
    /// multiply carries changes only upwards, and keys such as the bits of coordinates
    /// with short fractions end in zeros, which would otherwise share the low bits and so
    /// the bucket (rustc-hash finishes the same way).
    fn finish(&self) -> u64 {
        self.0.rotate_left(26)
    }

    /// Eight bytes a word (slices of integers, such as arrays of coordinates, come here).
    fn write(&mut self, bytes: &[u8]) {
        let mut words = bytes.chunks_exact(8);
        for word in &mut words {
            self.add(u64::from_le_bytes(word.try_into().unwrap_or_default()));
        }
        let rest = words.remainder();
        if !rest.is_empty() {
            let mut last = [0; 8];
            last[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(last));
        }
    }

    fn write_i64(&mut self, value: i64) {
        self.add(value as u64);
    }

    fn write_u32(&mut self, value: u32) {
        self.add(u64::from(value));
    }

    fn write_u64(&mut self, value: u64) {
        self.add(value);
    }

    fn write_usize(&mut self, value: usize) {
        self.add(value as u64);
    }
}
