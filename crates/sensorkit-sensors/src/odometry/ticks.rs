//! Encoder counter increments, with the wrap-around of fixed-width unsigned counters.
//!
//! A `bits`-bit unsigned counter counts modulo `2^bits`. Between two readings the wheel is
//! assumed to have moved less than half a revolution of the counter, so the increment is the
//! difference taken modulo `2^bits` into `[−2^(bits−1), 2^(bits−1))`:
//!
//! ```text
//! ΔN = ((N_k − N_{k−1}) mod 2^bits), minus 2^bits when ≥ 2^(bits−1)
//! ```
//!
//! Without a width (`None`), counters are plain integers and `ΔN = N_k − N_{k−1}`.

use sensorkit_core::error::{Error, Result};

/// The width of an encoder's counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CounterWidth {
    /// Counters never wrap.
    #[default]
    Unbounded,
    /// Unsigned counters of `bits` bits (1 to 62), e.g. 16 or 32.
    Bits(u32),
}

impl CounterWidth {
    /// From the optional `encoder_bits` of a `robot` record; bits must be in 1..=62.
    pub fn from_bits(bits: Option<u32>) -> Result<Self> {
        match bits {
            None => Ok(CounterWidth::Unbounded),
            Some(b) if (1..=62).contains(&b) => Ok(CounterWidth::Bits(b)),
            Some(b) => Err(Error::invalid(format!("encoder_bits is {b}, expected 1 to 62"))),
        }
    }
}

/// The tick increment from `previous` to `current`, unwrapping a counter of `width`.
///
/// ```
/// use sensorkit::odometry::{tick_delta, CounterWidth};
/// // A 16-bit counter going forward through its wrap: 65530 → 4 is +10 ticks.
/// assert_eq!(tick_delta(65530, 4, CounterWidth::Bits(16)), 10);
/// // And backward: 4 → 65530 is −10.
/// assert_eq!(tick_delta(4, 65530, CounterWidth::Bits(16)), -10);
/// assert_eq!(tick_delta(4, 65530, CounterWidth::Unbounded), 65526);
/// ```
pub fn tick_delta(previous: i64, current: i64, width: CounterWidth) -> i64 {
    match width {
        CounterWidth::Unbounded => current.wrapping_sub(previous),
        CounterWidth::Bits(bits) => {
            let modulus = 1i64 << bits;
            let d = current.wrapping_sub(previous).rem_euclid(modulus);
            if d >= modulus / 2 {
                d - modulus
            } else {
                d
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixteen_and_thirty_two_bit_counters_unwrap_both_ways() {
        let w16 = CounterWidth::Bits(16);
        assert_eq!(tick_delta(100, 250, w16), 150);
        assert_eq!(tick_delta(250, 100, w16), -150);
        assert_eq!(tick_delta(65535, 0, w16), 1);
        assert_eq!(tick_delta(0, 65535, w16), -1);
        // The largest forward step is 2^15 − 1; 2^15 is read as backward.
        assert_eq!(tick_delta(0, 32767, w16), 32767);
        assert_eq!(tick_delta(0, 32768, w16), -32768);
        let w32 = CounterWidth::Bits(32);
        assert_eq!(tick_delta(4_294_967_290, 5, w32), 11);
        assert_eq!(tick_delta(5, 4_294_967_290, w32), -11);
        assert_eq!(tick_delta(1000, 1000, w32), 0);
        // Unbounded counters are plain differences, negative values included.
        assert_eq!(tick_delta(-5, 7, CounterWidth::Unbounded), 12);
        assert_eq!(tick_delta(4_294_967_290, 5, CounterWidth::Unbounded), -4_294_967_285);
    }

    #[test]
    fn summing_unwrapped_increments_recovers_the_true_count() {
        // A wheel that runs 200 000 ticks forward then 150 000 back, read by a 16-bit counter.
        let truth: Vec<i64> = (0..=200).map(|k| k * 1000).chain((1..=150).map(|k| 200_000 - k * 1000)).collect();
        let wrapped: Vec<i64> = truth.iter().map(|t| t.rem_euclid(65536)).collect();
        let total: i64 = wrapped.windows(2).map(|w| tick_delta(w[0], w[1], CounterWidth::Bits(16))).sum();
        assert_eq!(total, 50_000);
    }

    #[test]
    fn counter_widths_outside_one_to_sixty_two_bits_are_errors() {
        assert_eq!(CounterWidth::from_bits(None).unwrap(), CounterWidth::Unbounded);
        assert_eq!(CounterWidth::from_bits(Some(16)).unwrap(), CounterWidth::Bits(16));
        assert!(CounterWidth::from_bits(Some(0)).is_err());
        assert!(CounterWidth::from_bits(Some(64)).is_err());
    }
}
