//! White current noise: one standard-normal sample per communication step from a seeded ChaCha8
//! stream whose word position is part of the plant state, so a saved state continues the same
//! sequence (the FMU's get/set/serialize state round trip included). The stream number (an
//! input, 0 by default) selects one of 2^64 independent sequences of the seed: a master sets
//! it per trial, so that trials that all restart the plant still see independent noise.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The seeded generator and where it is in its stream.
#[derive(Clone, Debug)]
pub(crate) struct CurrentNoise {
    rng: ChaCha8Rng,
}

impl CurrentNoise {
    /// The stream of `seed`, at its start.
    pub fn new(seed: i32) -> Self {
        // Every i32 is a seed: its bits as u32, widened.
        CurrentNoise {
            rng: ChaCha8Rng::seed_from_u64(u64::from(seed as u32)),
        }
    }
    /// Moves to word position `pos` (an integer in [0, 2^53], checked by `State::from_array`).
    pub fn seek(&mut self, pos: f64) {
        self.rng.set_word_pos(pos as u128);
    }
    /// Selects stream `stream` of the seed, at the same word position.
    pub fn set_stream(&mut self, stream: u64) {
        self.rng.set_stream(stream);
    }
    /// The stream drawn from.
    pub fn stream(&self) -> u64 {
        self.rng.get_stream()
    }
    /// The word position of the next draw, as the state stores it.
    pub fn pos(&self) -> f64 {
        self.rng.get_word_pos() as f64
    }
    /// The next standard-normal sample.
    pub fn draw(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}
