//! Seeds derived from the suite seed and a scene's index (never from a thread).

/// SplitMix64 of `seed` mixed with `index` and `stream`: decorrelated seeds for each
/// scene, trial and use.
pub(crate) fn derive_seed(seed: u64, index: u64, stream: u64) -> u64 {
    let mut z = seed
        .wrapping_add(index.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(stream.wrapping_mul(0xD1B5_4A32_D192_ED03))
        .wrapping_add(0x632B_E59B_D9B4_E019);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Stream of a scene's own seed (from the suite seed and the scene index).
pub(crate) const STREAM_SCENE: u64 = 1;
/// Stream of the random policy's set (from the scene seed).
pub(crate) const STREAM_RANDOM_SET: u64 = 2;
/// Stream of the random policy's loop continuation (from the scene seed and the trial).
pub(crate) const STREAM_RANDOM_LOOP: u64 = 3;
/// Stream of a trial's pixel noise (from the scene seed and the trial).
pub(crate) const STREAM_NOISE: u64 = 4;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_and_indices_give_different_seeds() {
        let a = derive_seed(7, 0, STREAM_SCENE);
        assert_ne!(a, derive_seed(7, 1, STREAM_SCENE));
        assert_ne!(a, derive_seed(7, 0, STREAM_NOISE));
        assert_ne!(a, derive_seed(8, 0, STREAM_SCENE));
        assert_eq!(a, derive_seed(7, 0, STREAM_SCENE));
    }
}
