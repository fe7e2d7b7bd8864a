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
    _mm256_loadu_pd, _mm256_max_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_sqrt_pd,
    _mm256_storeu_pd, _mm256_sub_pd, _mm256_xor_pd, _CMP_GT_OQ, _CMP_LT_OQ,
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
}
