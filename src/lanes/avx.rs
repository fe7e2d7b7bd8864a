//! The four wheels in one AVX register, for the right-hand side's AVX build
//! (`Bogie::accelerations_avx`). The compiler, left to itself, vectorised the array
//! lanes of [`super::Wheels`] mostly two at a time even there; these are the same
//! operations four at a time. Each is the IEEE operation of its scalar twin (no FMA),
//! and `max` and the comparisons are chosen to treat NaN and signed zeros as `f64`
//! does, so the lanes stay bit for bit the scalar results (tested in `contact`).
//!
//! # Safety
//!
//! The operations execute AVX instructions. A `WheelsAvx` is made only by
//! [`Lanes::from_array`] or [`Real::splat`], and the crate calls those only on the path
//! that `Bogie` enters after `is_x86_feature_detected!("avx")` (and in tests that check
//! it first). The type is not exported beyond the crate.

use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_blendv_pd, _mm256_cmp_pd, _mm256_div_pd,
    _mm256_loadu_pd, _mm256_max_pd, _mm256_mul_pd, _mm256_permute2f128_pd, _mm256_set1_pd,
    _mm256_set_m128d, _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm256_unpackhi_pd,
    _mm256_unpacklo_pd, _mm256_xor_pd, _mm_set1_pd, _CMP_GT_OQ, _CMP_LT_OQ,
};
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::{lane_sin_cos, Lanes, Real, WHEELS};

/// Four lanes of f64 in one AVX register: front left, front right, rear left, rear
/// right.
#[derive(Clone, Copy)]
pub(crate) struct WheelsAvx(__m256d);

/// A comparison's outcome: all bits set in a lane where it holds.
#[derive(Clone, Copy)]
pub(crate) struct MaskAvx(__m256d);

macro_rules! binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for WheelsAvx {
            type Output = WheelsAvx;
            #[inline(always)]
            fn $method(self, other: WheelsAvx) -> WheelsAvx {
                // SAFETY: a WheelsAvx exists only where the CPU has AVX (module text).
                WheelsAvx(unsafe { $intrinsic(self.0, other.0) })
            }
        }
    };
}

binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);

impl Neg for WheelsAvx {
    type Output = WheelsAvx;
    /// The sign bit flipped, as `-x` on an `f64` (NaN included).
    #[inline(always)]
    fn neg(self) -> WheelsAvx {
        // SAFETY: as for every operation of this type (module text).
        WheelsAvx(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

impl Real for WheelsAvx {
    type Mask = MaskAvx;

    #[inline(always)]
    fn splat(value: f64) -> Self {
        // SAFETY: called only on the AVX path (module text).
        WheelsAvx(unsafe { _mm256_set1_pd(value) })
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: as for every operation of this type (module text).
        WheelsAvx(unsafe { _mm256_sqrt_pd(self.0) })
    }

    /// `f64::max` as the contact formulas use it, against a number: `vmaxpd` returns its
    /// second operand when the first is NaN (then the number, as `f64::max` does) and
    /// when both are zeros (then `other`, as the scalar code gives for `x.max(0.0)`).
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // SAFETY: as for every operation of this type (module text).
        WheelsAvx(unsafe { _mm256_max_pd(self.0, other.0) })
    }

    #[inline(always)]
    fn gt(self, other: Self) -> MaskAvx {
        // SAFETY: as for every operation of this type (module text).
        MaskAvx(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, other.0) })
    }

    #[inline(always)]
    fn lt(self, other: Self) -> MaskAvx {
        // SAFETY: as for every operation of this type (module text).
        MaskAvx(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, other.0) })
    }

    #[inline(always)]
    fn and(a: MaskAvx, b: MaskAvx) -> MaskAvx {
        // SAFETY: as for every operation of this type (module text).
        MaskAvx(unsafe { _mm256_and_pd(a.0, b.0) })
    }

    #[inline(always)]
    fn select(mask: MaskAvx, yes: Self, no: Self) -> Self {
        // SAFETY: as for every operation of this type (module text).
        WheelsAvx(unsafe { _mm256_blendv_pd(no.0, yes.0, mask.0) })
    }

    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        lane_sin_cos(self)
    }
}

impl Lanes for WheelsAvx {
    #[inline(always)]
    fn from_array(values: [f64; WHEELS]) -> Self {
        // SAFETY: called only on the AVX path (module text); the load reads the four
        // values of the array.
        WheelsAvx(unsafe { _mm256_loadu_pd(values.as_ptr()) })
    }

    #[inline(always)]
    fn to_array(self) -> [f64; WHEELS] {
        let mut out = [0.0; WHEELS];
        // SAFETY: as for every operation of this type; the store writes the four values
        // of the array.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }

    /// In registers: each value doubled into a half and the halves joined. From an
    /// array the four scalars went through memory, and the vector load of the four
    /// stores stalled on store forwarding.
    #[inline(always)]
    fn per_wheelset(front: f64, rear: f64) -> Self {
        // SAFETY: register operations only, as for every operation of this type.
        WheelsAvx(unsafe { _mm256_set_m128d(_mm_set1_pd(rear), _mm_set1_pd(front)) })
    }

    /// Four columns at a time: each lane's four values interpolated in one register
    /// (the same multiply and add per value), then the 4 × 4 block transposed in
    /// registers. Filling the lanes from four scalars each went through memory, and
    /// the vector load of the four stores stalled on store forwarding. Columns beyond
    /// the last whole block of four, if any, are filled as the default does.
    #[inline(always)]
    fn interpolated_columns<const N: usize>(
        segments: [&[[f64; N]; 2]; WHEELS],
        fractions: [f64; WHEELS],
    ) -> [Self; N] {
        let mut columns = [Self::splat(0.0); N];
        for first in (0..N - N % 4).step_by(4) {
            let row = |lane: usize| {
                let [value, slope] = segments[lane];
                let (value, slope) = (&value[first..first + 4], &slope[first..first + 4]);
                // SAFETY: as for every operation of this type (module text); each load
                // reads the four values of a four-value slice.
                unsafe {
                    _mm256_add_pd(
                        _mm256_loadu_pd(value.as_ptr()),
                        _mm256_mul_pd(
                            _mm256_set1_pd(fractions[lane]),
                            _mm256_loadu_pd(slope.as_ptr()),
                        ),
                    )
                }
            };
            let (a, b, c, d) = (row(0), row(1), row(2), row(3));
            // SAFETY: register operations only, as for every operation of this type.
            unsafe {
                // [a0 b0 a2 b2], [a1 b1 a3 b3], [c0 d0 c2 d2], [c1 d1 c3 d3]
                let ab_even = _mm256_unpacklo_pd(a, b);
                let ab_odd = _mm256_unpackhi_pd(a, b);
                let cd_even = _mm256_unpacklo_pd(c, d);
                let cd_odd = _mm256_unpackhi_pd(c, d);
                columns[first] = WheelsAvx(_mm256_permute2f128_pd::<0x20>(ab_even, cd_even));
                columns[first + 1] = WheelsAvx(_mm256_permute2f128_pd::<0x20>(ab_odd, cd_odd));
                columns[first + 2] = WheelsAvx(_mm256_permute2f128_pd::<0x31>(ab_even, cd_even));
                columns[first + 3] = WheelsAvx(_mm256_permute2f128_pd::<0x31>(ab_odd, cd_odd));
            }
        }
        for k in N - N % 4..N {
            columns[k] = Self::from_array(std::array::from_fn(|lane| {
                let [value, slope] = segments[lane];
                value[k] + fractions[lane] * slope[k]
            }));
        }
        columns
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Wheels;

    /// The row-wise interpolation and its in-register transpose put every value in its
    /// column and lane, bit for bit as the default's one value at a time: for twelve
    /// columns (the table's, three whole blocks) and for seven (a block and a tail).
    #[test]
    fn interpolated_columns_are_the_defaults_bit_for_bit() {
        assert!(
            crate::lanes::has_avx(),
            "this CPU has no AVX, so the AVX lanes cannot be compared"
        );
        check::<12>();
        check::<7>();
    }

    /// Each wheelset's value in both of its wheels' lanes, bits kept (signed zero, NaN).
    #[test]
    fn per_wheelset_fills_the_lanes_of_the_default() {
        assert!(
            crate::lanes::has_avx(),
            "this CPU has no AVX, so the AVX lanes cannot be compared"
        );
        for (front, rear) in [(1.5, -2.25), (-0.0, 0.0), (f64::NAN, f64::INFINITY)] {
            let avx = WheelsAvx::per_wheelset(front, rear).to_array();
            let default = Wheels::per_wheelset(front, rear).to_array();
            assert_eq!(avx.map(f64::to_bits), default.map(f64::to_bits));
            assert_eq!(
                avx.map(f64::to_bits),
                [front, front, rear, rear].map(f64::to_bits)
            );
        }
    }

    fn check<const N: usize>() {
        // Distinct values in every row, column and segment, with the fractions of a
        // segment's ends, inner points and a signed zero among the values.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for round in 0..200 {
            let segments: [[[f64; N]; 2]; WHEELS] = std::array::from_fn(|lane| {
                std::array::from_fn(|part| {
                    std::array::from_fn(|k| {
                        if round == 0 && lane == 1 && k == 0 {
                            -0.0
                        } else {
                            next() * 10f64.powi((k as i32 % 5) - 2 + part as i32)
                        }
                    })
                })
            });
            let fractions = match round {
                0 => [0.0, 1.0, 0.5, 0.25],
                _ => std::array::from_fn(|_| next() + 0.5),
            };
            let by_row = segments.each_ref();
            let avx = WheelsAvx::interpolated_columns(by_row, fractions);
            let one_by_one = Wheels::interpolated_columns(by_row, fractions);
            for k in 0..N {
                let (avx, one) = (avx[k].to_array(), one_by_one[k].to_array());
                for lane in 0..WHEELS {
                    let [value, slope] = segments[lane];
                    let expected = value[k] + fractions[lane] * slope[k];
                    assert_eq!(one[lane].to_bits(), expected.to_bits(), "column {k}");
                    assert_eq!(
                        avx[lane].to_bits(),
                        expected.to_bits(),
                        "N = {N}, round {round}, column {k}, lane {lane}"
                    );
                }
            }
        }
    }
}
