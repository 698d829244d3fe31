//! Arithmetic on values that come from outside the FMU (parameters a master sets, a restored FMU
//! state): the same results as `f64::clamp` wherever its bounds are valid, and no panic where
//! they are not (`f64::clamp` panics when min > max or a bound is NaN, which a value from outside
//! must never be able to cause: such a panic would be caught at the C ABI, but its message would
//! reach the master's stderr).

/// `x` limited to `[lo, hi]`: exactly `x.clamp(lo, hi)` for `lo <= hi` (NaN `x` stays NaN);
/// for bounds that are not an interval (lo > hi, NaN), a number between them, never a panic.
#[inline]
pub fn clip(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// `x` limited to `[-m, m]`.
#[inline]
pub fn clip_sym(x: f64, m: f64) -> f64 {
    clip(x, -m, m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_is_clamp_where_clamp_is_defined_and_never_panics() {
        let xs = [-3.0, -1.0, -0.0, 0.0, 0.5, 1.0, 7.0, f64::INFINITY, f64::NEG_INFINITY];
        for &x in &xs {
            for (lo, hi) in [(-1.0, 1.0), (0.0, 0.0), (-0.0, 2.0), (f64::NEG_INFINITY, 3.0)] {
                assert_eq!(clip(x, lo, hi).to_bits(), x.clamp(lo, hi).to_bits(), "{x} in [{lo}, {hi}]");
            }
        }
        assert!(clip(f64::NAN, -1.0, 1.0).is_nan());
        // Bounds from a crafted state: no panic, where f64::clamp would.
        assert_eq!(clip(0.5, 1.3e163, -1.3e163), 1.3e163);
        assert_eq!(clip(0.5, f64::NAN, f64::NAN), 0.5);
        assert_eq!(clip_sym(5.0, -2.0), -2.0);
    }
}
