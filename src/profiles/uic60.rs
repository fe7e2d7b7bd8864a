//! The UIC60 (60E1, EN 13674-1) rail head from its arcs: R300 on top, R80 and R13 towards
//! the corner, then the 1:20 flank. Symmetric about the rail's centreline; uncanted
//! (the track layout applies the inclination). Dimensions as published for 60E1 (typed
//! from `shared/data/profiles/60e1_head_geometry.txt`).

use super::{Profile, ProfilePoint};

/// End of the R300 arc (tangent to R80) [mm].
const T1: f64 = 10.228;
/// Centre of the R80 arc.
const C2: (f64, f64) = (7.500_533, -80.127_896);
/// End of the R80 arc (tangent to R13).
const T2: f64 = 26.026_5;
/// Centre of the R13 arc.
const C3: (f64, f64) = (23.016_030, -14.949_147);
/// End of the R13 arc, start of the flank.
const T3: (f64, f64) = (35.999_811, -14.299_958);
/// The flank falls 20 mm per mm outwards (1:20 from the vertical).
const FLANK_SLOPE: f64 = -20.0;
/// The head is used down to 34 mm below the top: far below any flange contact.
const HALF_WIDTH: f64 = 37.0;

/// The 60E1 head: u across the head from the centreline, v up from the top.
#[derive(Debug, Clone, Copy, Default)]
pub struct Uic60Head;

fn arc(centre: (f64, f64), radius: f64, x: f64) -> ProfilePoint {
    let dx = x - centre.0;
    let root = (radius * radius - dx * dx).max(0.0).sqrt();
    ProfilePoint {
        height: centre.1 + root,
        slope: -dx / root,
        second: -radius * radius / (root * root * root),
    }
}

impl Profile for Uic60Head {
    fn domain(&self) -> (f64, f64) {
        (-HALF_WIDTH, HALF_WIDTH)
    }

    fn at(&self, u: f64) -> Option<ProfilePoint> {
        if !(u.abs() <= HALF_WIDTH) {
            return None;
        }
        let x = u.abs();
        let half = if x <= T1 {
            arc((0.0, -300.0), 300.0, x)
        } else if x <= T2 {
            arc(C2, 80.0, x)
        } else if x <= T3.0 {
            arc(C3, 13.0, x)
        } else {
            ProfilePoint {
                height: T3.1 + FLANK_SLOPE * (x - T3.0),
                slope: FLANK_SLOPE,
                second: 0.0,
            }
        };
        let sign = if u < 0.0 { -1.0 } else { 1.0 };
        Some(ProfilePoint {
            slope: sign * half.slope,
            ..half
        })
    }

    fn describe(&self) -> String {
        "UIC60 / 60E1 head (R300, R80, R13, 1:20 flank)".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arcs_are_tangent_where_they_meet() {
        let p = Uic60Head;
        for x in [T1, T2, T3.0] {
            let a = p.at(x - 1e-7).unwrap();
            let b = p.at(x + 1e-7).unwrap();
            assert!((a.height - b.height).abs() < 1e-5, "height at {x}");
            assert!(
                (a.slope - b.slope).abs() < 2e-4 * (1.0 + a.slope.abs()),
                "slope at {x}: {} {}",
                a.slope,
                b.slope
            );
        }
        // Top of the head and its 300 mm crown radius.
        let top = p.at(0.0).unwrap();
        assert_eq!(top.height, 0.0);
        assert!((top.curvature() + 1.0 / 300.0).abs() < 1e-12);
        // Symmetric.
        assert_eq!(p.at(-20.0).unwrap().height, p.at(20.0).unwrap().height);
        assert_eq!(p.at(-20.0).unwrap().slope, -p.at(20.0).unwrap().slope);
        // 72 mm head width at 14.3 mm below the top (the published tangent point is
        // rounded to 1e-6 mm in its coordinates: the arcs put it 1.2e-5 mm lower).
        assert!((p.at(T3.0).unwrap().height + 14.299958).abs() < 2e-5);
    }
}
