//! The S1002 wheel profile from its standard's piecewise definition (eight sections:
//! polynomials, arcs and lines). Coefficients as published in the definition of the
//! profile (EN 13715 / UIC 510-2; typed from `shared/data/profiles/s1002_coefficients.txt`).

use super::{Profile, ProfilePoint};

// Section A: F = AA − BA·S, S ∈ [32.15796, 60].
const AA: f64 = 1.364_323_640;
const BA: f64 = 0.066_666_667;
// Section B: F = AB − BB S + CB S² − DB S³ + EB S⁴ − FB S⁵ + GB S⁶ − HB S⁷ + IB S⁸.
const B_COEFFS: [f64; 9] = [
    0.0,
    -3.358_537_058e-02,
    1.565_681_624e-03,
    -2.810_427_944e-05,
    5.844_240_864e-08,
    -1.562_379_023e-08,
    5.309_217_349e-15,
    -5.957_839_843e-12,
    2.646_656_573e-13,
];
// Section C: F = −AC − BC S − CC S² − … − HC S⁷.
const C_COEFFS: [f64; 8] = [
    -4.320_221_063e+03,
    -1.038_384_026e+03,
    -1.065_501_873e+02,
    -6.051_367_875,
    -2.054_332_446e-01,
    -4.169_739_389e-03,
    -4.687_195_829e-05,
    -2.252_755_540e-07,
];
// Section D: F = AD − sqrt(BD² − (S + CD)²).
const AD: f64 = 16.446;
const BD: f64 = 13.0;
const CD: f64 = 26.210_665;
// Section E: F = −AE − BE·S.
const AE: f64 = 93.576_667_419;
const BE: f64 = 2.747_477_419;
// Sections F, G, H: F = A + sqrt(B² − (S + C)²).
const ARC_F: (f64, f64, f64) = (8.834_924_130, 20.0, 58.558_326_413);
const ARC_G: (f64, f64, f64) = (16.0, 12.0, 55.0);
const ARC_H: (f64, f64, f64) = (9.519_259_302, 20.5, 49.5);

/// Section bounds, flange back to field side.
pub const SECTION_BOUNDS: [f64; 9] = [
    -70.0,
    -62.764_705_882,
    -49.662_510_381,
    -39.764_473_993,
    -38.426_669_071,
    -35.0,
    -26.0,
    32.157_96,
    60.0,
];

/// The S1002 wheel: S from the tape circle (flange back at −70 mm, field side to +60 mm).
#[derive(Debug, Clone, Copy, Default)]
pub struct S1002;

fn polynomial(c: &[f64], s: f64) -> ProfilePoint {
    let (mut v, mut d1, mut d2) = (0.0, 0.0, 0.0);
    // Horner's scheme carried to the second derivative.
    for &ck in c.iter().rev() {
        d2 = d2 * s + d1 * 2.0;
        d1 = d1 * s + v;
        v = v * s + ck;
    }
    ProfilePoint {
        height: v,
        slope: d1,
        second: d2,
    }
}

/// A + sign·sqrt(B² − (S + C)²) with derivatives. At the end of the flange back the
/// root vanishes (vertical tangent); the slope is then infinite and reported as such.
fn arc(a: f64, b: f64, c: f64, sign: f64, s: f64) -> ProfilePoint {
    let u = s + c;
    let root = (b * b - u * u).max(0.0).sqrt();
    ProfilePoint {
        height: a + sign * root,
        slope: -sign * u / root,
        second: -sign * b * b / (root * root * root),
    }
}

impl Profile for S1002 {
    fn domain(&self) -> (f64, f64) {
        (SECTION_BOUNDS[0], SECTION_BOUNDS[8])
    }

    fn at(&self, s: f64) -> Option<ProfilePoint> {
        let b = &SECTION_BOUNDS;
        if !(s >= b[0] && s <= b[8]) {
            return None;
        }
        Some(if s >= b[7] {
            ProfilePoint {
                height: AA - BA * s,
                slope: -BA,
                second: 0.0,
            }
        } else if s >= b[6] {
            polynomial(&B_COEFFS, s)
        } else if s >= b[5] {
            polynomial(&C_COEFFS, s)
        } else if s >= b[4] {
            arc(AD, BD, CD, -1.0, s)
        } else if s >= b[3] {
            ProfilePoint {
                height: -AE - BE * s,
                slope: -BE,
                second: 0.0,
            }
        } else if s >= b[2] {
            arc(ARC_F.0, ARC_F.1, ARC_F.2, 1.0, s)
        } else if s >= b[1] {
            arc(ARC_G.0, ARC_G.1, ARC_G.2, 1.0, s)
        } else {
            arc(ARC_H.0, ARC_H.1, ARC_H.2, 1.0, s)
        })
    }

    fn describe(&self) -> String {
        "S1002 (standard piecewise definition)".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_points_of_the_standard() {
        let p = S1002;
        // The tape circle: F = 0, the flange tip F = 28 mm at S = −55, flange back end.
        assert_eq!(p.at(0.0).unwrap().height, 0.0);
        let tip = p.at(-55.0).unwrap();
        assert!((tip.height - 28.0).abs() < 1e-9, "{}", tip.height);
        assert!(tip.slope.abs() < 1e-12, "the flange tip is a crest");
        assert!(p.at(-70.0001).is_none() && p.at(60.0001).is_none());
    }

    #[test]
    fn sections_join_continuously_with_continuous_slope() {
        let p = S1002;
        for &s in &SECTION_BOUNDS[1..8] {
            let left = p.at(s - 1e-9).unwrap();
            let right = p.at(s + 1e-9).unwrap();
            // The published coefficients are rounded: the large ones of section C make
            // it meet its neighbours to 1.2e-4 mm (S = -35) and 3.7e-5 mm (S = -26),
            // everywhere else to 1e-7 mm; slopes to 8e-6.
            let jump = (left.height - right.height).abs();
            assert!(jump < 2e-4, "height jump {jump} at {s}");
            let kink = (left.slope - right.slope).abs();
            assert!(kink < 1e-5, "slope jump {kink} at {s}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let p = S1002;
        for s in [-65.0, -55.5, -45.0, -39.0, -36.0, -30.0, -10.0, 6.3, 40.0] {
            // h = 1e-3 mm: section C's large coefficients cancel to ~1e-11 mm, which a
            // smaller h would blow up in the second difference.
            let h = 1e-3;
            let (m, c, pl) = (p.at(s - h).unwrap(), p.at(s).unwrap(), p.at(s + h).unwrap());
            let slope = (pl.height - m.height) / (2.0 * h);
            let second = (pl.height - 2.0 * c.height + m.height) / (h * h);
            assert!(
                (c.slope - slope).abs() < 1e-6 * (1.0 + slope.abs()),
                "slope at {s}"
            );
            assert!(
                (c.second - second).abs() < 1e-3 * (1.0 + second.abs()),
                "second at {s}: {} vs {second}",
                c.second
            );
        }
    }
}
