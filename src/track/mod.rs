//! The track's alignment as a function of the distance s along it (issue "Real track",
//! `docs/track.md`): curvature κ(s) and cant φ_t(s), built from straight, transition and
//! constant-radius sections. A transition is a clothoid with a linear cant ramp: κ and
//! φ_t change linearly in s from the section before to the section after, so κ and φ_t
//! are piecewise linear and continuous, and dκ/ds and dφ_t/ds piecewise constant.
//!
//! Signs: κ = 1/R > 0 turns towards +y, the left rail (the spec's y points left); cant
//! φ_t > 0 raises the outer rail of such a curve, the right one, so that gravity's share
//! along the track plane points towards the curve's centre.
//!
//! This module is the geometry alone; the bodies' equations in the track-following frame
//! are in `bogie::track_following`.

pub mod description;
pub mod generated;
pub mod irregularities;

use thiserror::Error;

use crate::support::figure::Figure;

/// The largest cant accepted \[rad\]: 0.2 rad is about 300 mm over the 1.5 m between the
/// rails, far beyond any line (cant rarely exceeds 180 mm).
pub const MAX_CANT: f64 = 0.2;
/// The smallest curve radius accepted \[m\].
pub const MIN_RADIUS: f64 = 1.0;

/// One piece of the alignment, in the order it is run over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Section {
    /// κ = φ_t = 0 over `length`.
    Straight { length: f64 },
    /// κ and φ_t linear in s from the previous section's end values to the next
    /// section's (a clothoid and a linear cant ramp).
    Transition { length: f64 },
    /// A constant curve: `radius` signed as κ (positive turns left), `cant` signed as
    /// φ_t.
    Curve { length: f64, radius: f64, cant: f64 },
}

/// The alignment at one s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// κ \[1/m\].
    pub curvature: f64,
    /// φ_t \[rad\].
    pub cant: f64,
    /// dκ/ds \[1/m²\].
    pub curvature_rate: f64,
    /// dφ_t/ds \[rad/m\].
    pub cant_rate: f64,
}

/// Where the centreline at distance d from a point lies in that point's tangent frame
/// (small angles): its heading relative to the point's tangent and its lateral offset
/// from the tangent line, towards +y.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Chord {
    /// Δθ = ∫₀ᵈ κ(s + u) du \[rad\].
    pub heading: f64,
    /// e = ∫₀ᵈ (d − u) κ(s + u) du \[m\]: κ d²/2 on a constant curve, on either side.
    pub offset: f64,
}

/// An alignment that cannot be run: which section, which field, which value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrackError {
    #[error("section {section}: {field} = {} {reason}", Figure(*value))]
    Value {
        /// 1-based.
        section: usize,
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    #[error("section {section}: a transition needs a curve or a straight on each side")]
    TransitionAtAnEnd { section: usize },
    #[error("section {section}: a transition follows a transition; join them into one")]
    TransitionAfterTransition { section: usize },
    #[error("section {section}: the transition of {} m is shorter than the wheelbase {} m", Figure(*length), Figure(*wheelbase))]
    TransitionShorterThanWheelbase {
        section: usize,
        length: f64,
        wheelbase: f64,
    },
    #[error("the track has no section")]
    Empty,
}

/// κ(s) and φ_t(s) as the corners of two piecewise-linear functions. Before the first
/// section the first section's start holds, after the last its end: a run that goes
/// beyond the described track stays on its last section (a curve goes on as a curve).
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// (s, κ, φ_t) at each section boundary, s ascending from 0; a constant section
    /// contributes its two ends, a transition none of its own.
    corners: Vec<[f64; 3]>,
    /// (dκ/ds, dφ_t/ds) between corners k and k + 1: the right-hand side multiplies.
    rates: Vec<[f64; 2]>,
}

/// The linear piece of the alignment that holds a point: its bounds (infinite before
/// the first corner and after the last) and the point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    pub start: f64,
    pub end: f64,
    pub point: TrackPoint,
}

fn check(
    section: usize,
    field: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), TrackError> {
    if ok {
        Ok(())
    } else {
        Err(TrackError::Value {
            section,
            field,
            value,
            reason,
        })
    }
}

impl Alignment {
    /// The straight that irregular rails lie on when no track is given: one section as
    /// long as the wheelbase (the alignment goes straight on beyond its ends).
    pub fn straight(wheelbase: f64) -> Result<Self, TrackError> {
        Self::new(&[Section::Straight { length: wheelbase }], wheelbase)
    }

    /// The alignment of `sections`, each checked: lengths finite and > 0, radii finite
    /// and at least [`MIN_RADIUS`] in size, cants finite and within ±[`MAX_CANT`],
    /// transitions between two constant sections and at least `wheelbase` long (both
    /// wheelsets of a bogie then see a curvature of the same transition or of its ends).
    pub fn new(sections: &[Section], wheelbase: f64) -> Result<Self, TrackError> {
        if sections.is_empty() {
            return Err(TrackError::Empty);
        }
        let ends = |k: usize| -> Option<(f64, f64)> {
            match sections.get(k)? {
                Section::Straight { .. } => Some((0.0, 0.0)),
                Section::Curve { radius, cant, .. } => Some((1.0 / radius, *cant)),
                Section::Transition { .. } => None,
            }
        };
        let mut corners = Vec::with_capacity(2 * sections.len());
        let mut s = 0.0;
        for (k, section) in sections.iter().enumerate() {
            let n = k + 1;
            let length = match *section {
                Section::Straight { length } | Section::Transition { length } => length,
                Section::Curve {
                    length,
                    radius,
                    cant,
                } => {
                    check(n, "radius", radius, radius.is_finite(), "is not finite")?;
                    check(
                        n,
                        "radius",
                        radius,
                        radius.abs() >= MIN_RADIUS,
                        "is below 1 m in size",
                    )?;
                    check(n, "cant", cant, cant.is_finite(), "is not finite")?;
                    check(
                        n,
                        "cant",
                        cant,
                        cant.abs() <= MAX_CANT,
                        "is beyond ±0.2 rad",
                    )?;
                    length
                }
            };
            check(
                n,
                "length",
                length,
                length.is_finite() && length > 0.0,
                "must be finite and > 0 m",
            )?;
            match section {
                Section::Transition { length } => {
                    if k == 0 || k + 1 == sections.len() {
                        return Err(TrackError::TransitionAtAnEnd { section: n });
                    }
                    if ends(k - 1).is_none() {
                        return Err(TrackError::TransitionAfterTransition { section: n });
                    }
                    if *length < wheelbase {
                        return Err(TrackError::TransitionShorterThanWheelbase {
                            section: n,
                            length: *length,
                            wheelbase,
                        });
                    }
                }
                _ => {
                    let (curvature, cant) = ends(k).unwrap_or((0.0, 0.0));
                    corners.push([s, curvature, cant]);
                    corners.push([s + length, curvature, cant]);
                }
            }
            s += length;
        }
        Ok(Self::from_corners(corners))
    }

    /// The corners (s, κ, φ_t) at the sections' boundaries, as a saved state keeps them.
    pub fn corners(&self) -> &[[f64; 3]] {
        &self.corners
    }

    /// The alignment of saved `corners`, checked as [`Alignment::new`] leaves them: at
    /// least one, every value finite, s never decreasing, curvatures and cants within the
    /// bounds of a section.
    pub fn from_saved(corners: Vec<[f64; 3]>) -> Result<Self, String> {
        if corners.is_empty() {
            return Err("the saved track has no corner".into());
        }
        for (k, c) in corners.iter().enumerate() {
            let fine = c.iter().all(|v| v.is_finite())
                && c[1].abs() <= 1.0 / MIN_RADIUS
                && c[2].abs() <= MAX_CANT
                && (k == 0 || c[0] >= corners[k - 1][0]);
            if !fine {
                return Err(format!(
                    "the saved track's corner {k} is not a track's: {c:?}"
                ));
            }
        }
        Ok(Self::from_corners(corners))
    }

    fn from_corners(corners: Vec<[f64; 3]>) -> Self {
        let rates = corners
            .windows(2)
            .map(|w| {
                let span = w[1][0] - w[0][0];
                [(w[1][1] - w[0][1]) / span, (w[1][2] - w[0][2]) / span]
            })
            .collect();
        Self { corners, rates }
    }

    /// A straight of `straight` m (none if 0), a transition of `transition` m (none if
    /// 0; it needs the straight before it) and a curve of `radius` and `cant` that goes
    /// on: the command line's common case.
    pub fn curve(
        straight: f64,
        transition: f64,
        radius: f64,
        cant: f64,
        wheelbase: f64,
    ) -> Result<Self, TrackError> {
        let mut sections = Vec::new();
        if straight != 0.0 {
            sections.push(Section::Straight { length: straight });
        }
        if transition != 0.0 {
            sections.push(Section::Transition { length: transition });
        }
        // The last section goes on past its end: its length only has to be valid.
        sections.push(Section::Curve {
            length: 1.0,
            radius,
            cant,
        });
        Self::new(&sections, wheelbase)
    }

    /// The alignment at distance `s` \[m\].
    #[inline]
    pub fn at(&self, s: f64) -> TrackPoint {
        self.piece(s).point
    }

    /// The linear piece holding `s`, and the alignment there.
    #[inline(always)]
    pub fn piece(&self, s: f64) -> Piece {
        let corners = &self.corners;
        let last = corners.len() - 1;
        let flat = |c: &[f64; 3], start: f64, end: f64| Piece {
            start,
            end,
            point: TrackPoint {
                curvature: c[1],
                cant: c[2],
                curvature_rate: 0.0,
                cant_rate: 0.0,
            },
        };
        if !(s > corners[0][0]) {
            return flat(&corners[0], f64::NEG_INFINITY, corners[0][0]);
        }
        if s >= corners[last][0] {
            return flat(&corners[last], corners[last][0], f64::INFINITY);
        }
        // The segment [corners[k], corners[k + 1]] holding s.
        let k = corners.partition_point(|c| c[0] <= s) - 1;
        let (a, [curvature_rate, cant_rate]) = (&corners[k], self.rates[k]);
        let from = s - a[0];
        Piece {
            start: a[0],
            end: corners[k + 1][0],
            point: TrackPoint {
                curvature: a[1] + from * curvature_rate,
                cant: a[2] + from * cant_rate,
                curvature_rate,
                cant_rate,
            },
        }
    }

    /// The centreline at `s + d` seen from the tangent frame at `s` (d of either sign),
    /// exactly for the piecewise-linear κ: each piece between two corners is integrated
    /// by Simpson's rule, exact for its quadratic integrand (d − u) κ(u).
    pub fn chord(&self, s: f64, d: f64) -> Chord {
        let (low, high) = if d < 0.0 { (d, 0.0) } else { (0.0, d) };
        let (mut heading, mut offset) = (0.0, 0.0);
        let mut piece = |a: f64, b: f64| {
            let mid = 0.5 * (a + b);
            let kappa = |u: f64| self.at(s + u).curvature;
            let (ka, km, kb) = (kappa(a), kappa(mid), kappa(b));
            let width = b - a;
            heading += 0.5 * width * (ka + kb);
            offset += width / 6.0 * ((d - a) * ka + 4.0 * (d - mid) * km + (d - b) * kb);
        };
        let mut start = low;
        let first = self.corners.partition_point(|c| c[0] - s <= low);
        for corner in &self.corners[first..] {
            let u = corner[0] - s;
            if u >= high {
                break;
            }
            piece(start, u);
            start = u;
        }
        piece(start, high);
        // Integrated from low to high; from 0 to d < 0 the orientation turns.
        let sign = if d < 0.0 { -1.0 } else { 1.0 };
        Chord {
            heading: sign * heading,
            offset: sign * offset,
        }
    }

    /// The mirror image: the same track turning the other way.
    pub fn mirrored(&self) -> Self {
        Self::from_corners(self.corners.iter().map(|c| [c[0], -c[1], -c[2]]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WHEELBASE: f64 = 2.148;

    fn sample() -> Alignment {
        Alignment::new(
            &[
                Section::Straight { length: 100.0 },
                Section::Transition { length: 50.0 },
                Section::Curve {
                    length: 200.0,
                    radius: 1600.0,
                    cant: 0.0733,
                },
                Section::Transition { length: 40.0 },
                Section::Straight { length: 10.0 },
            ],
            WHEELBASE,
        )
        .unwrap()
    }

    #[test]
    fn straight_transition_curve_and_back() {
        let a = sample();
        assert_eq!(a.at(-5.0).curvature, 0.0);
        assert_eq!(a.at(50.0), a.at(0.0));
        // Halfway up the clothoid: half the curvature and cant, rates constant.
        let mid = a.at(125.0);
        assert!((mid.curvature - 0.5 / 1600.0).abs() < 1e-15);
        assert!((mid.cant - 0.5 * 0.0733).abs() < 1e-15);
        assert!((mid.curvature_rate - 1.0 / 1600.0 / 50.0).abs() < 1e-18);
        assert!((mid.cant_rate - 0.0733 / 50.0).abs() < 1e-15);
        let curve = a.at(250.0);
        assert_eq!((curve.curvature, curve.cant), (1.0 / 1600.0, 0.0733));
        assert_eq!((curve.curvature_rate, curve.cant_rate), (0.0, 0.0));
        // Down again over 40 m, then straight; beyond the end the last section holds.
        assert!(a.at(370.0).curvature_rate < 0.0);
        assert_eq!(a.at(395.0).curvature, 0.0);
        assert_eq!(a.at(1e6).curvature, 0.0);
    }

    #[test]
    fn curvature_and_cant_are_continuous_at_every_boundary() {
        let a = sample();
        for s in [100.0, 150.0, 350.0, 390.0] {
            let (before, after) = (a.at(s - 1e-9), a.at(s + 1e-9));
            assert!((before.curvature - after.curvature).abs() < 1e-12, "{s}");
            assert!((before.cant - after.cant).abs() < 1e-10, "{s}");
        }
    }

    #[test]
    fn a_left_curve_is_the_mirror_of_a_right_curve_exactly() {
        let left = Alignment::curve(20.0, 30.0, 600.0, 0.1, WHEELBASE).unwrap();
        let right = Alignment::curve(20.0, 30.0, -600.0, -0.1, WHEELBASE).unwrap();
        assert_eq!(left.mirrored(), right);
        for s in [0.0, 25.0, 35.5, 49.9, 80.0] {
            let (l, r) = (left.at(s), right.at(s));
            // Exactly (a straight's 0 against the mirror's −0 compares equal).
            assert_eq!(l.curvature, -r.curvature, "{s}");
            assert_eq!(l.cant, -r.cant, "{s}");
            assert_eq!(l.curvature_rate, -r.curvature_rate, "{s}");
        }
    }

    /// The chord against the integrals by brute force (the midpoint rule on 10⁵
    /// pieces: 1e-8 of the integral covers its error at a kink of κ and its rounding), across corners of the clothoid, on either side; on a constant curve
    /// κ d²/2 and κ d, the same for front and rear to the bit.
    #[test]
    fn chords_are_the_integrals_of_the_curvature() {
        let a = sample();
        for (s, d) in [
            (99.5, 1.074),
            (149.0, -1.074),
            (150.3, 1.074),
            (100.2, -1.074),
            (349.0, 2.5),
            (120.0, 60.0),
            (10.0, -30.0),
        ] {
            let n = 100_000;
            let (mut heading, mut offset) = (0.0, 0.0);
            for k in 0..n {
                let u = d * (k as f64 + 0.5) / n as f64;
                let kappa = a.at(s + u).curvature;
                heading += kappa * d / n as f64;
                offset += (d - u) * kappa * d / n as f64;
            }
            let c = a.chord(s, d);
            let close = |x: f64, reference: f64| (x - reference).abs() <= 1e-8 * reference.abs();
            assert!(close(c.heading, heading), "{s} {d}: {c:?} {heading}");
            assert!(close(c.offset, offset), "{s} {d}: {c:?} {offset}");
        }
        // Into the clothoid (κ' = 1/(1600 · 50) from s = 100): over the last L = 0.574 m
        // the heading is κ' L²/2 and the offset κ' L³/6, to the precision of L, whose
        // end s = 100.574 carries an ulp of 1.4e-14 m (2.5e-14 of L).
        let (rate, l) = (1.0 / 80_000.0, 100.574 - 100.0);
        let c = a.chord(99.5, 1.074);
        assert!((c.heading - rate * l * l / 2.0).abs() < 1e-13 * c.heading);
        assert!((c.offset - rate * l * l * l / 6.0).abs() < 1e-13 * c.offset);
        let (front, rear) = (a.chord(250.0, 1.074), a.chord(250.0, -1.074));
        assert_eq!(front.offset.to_bits(), rear.offset.to_bits());
        assert_eq!(front.heading, -rear.heading);
        assert!((front.offset - 1.074f64.powi(2) / 3200.0).abs() < 1e-18);
        assert!((front.heading - 1.074 / 1600.0).abs() < 1e-18);
        assert_eq!(a.chord(20.0, 1.074), Chord::default());
    }

    #[test]
    fn the_common_case_and_its_limits() {
        let a = Alignment::curve(0.0, 0.0, -1000.0, -0.05, WHEELBASE).unwrap();
        assert_eq!((a.at(0.0).curvature, a.at(1e4).cant), (-1e-3, -0.05));
        let error = Alignment::curve(0.0, 30.0, 1000.0, 0.0, WHEELBASE).unwrap_err();
        assert_eq!(error, TrackError::TransitionAtAnEnd { section: 1 });
    }

    #[test]
    fn bad_sections_are_named_with_their_field_and_value() {
        let curve = |radius: f64, cant: f64| Section::Curve {
            length: 10.0,
            radius,
            cant,
        };
        for (sections, message) in [
            (
                vec![curve(0.0, 0.0)],
                "section 1: radius = 0 is below 1 m in size",
            ),
            (
                vec![curve(0.5, 0.0)],
                "section 1: radius = 0.5 is below 1 m in size",
            ),
            (
                vec![curve(f64::NAN, 0.0)],
                "section 1: radius = NaN is not finite",
            ),
            (
                vec![curve(600.0, 0.25)],
                "section 1: cant = 0.25 is beyond ±0.2 rad",
            ),
            (
                vec![Section::Straight { length: -1.0 }],
                "section 1: length = -1 must be finite and > 0 m",
            ),
            (
                vec![
                    Section::Straight { length: 10.0 },
                    Section::Transition { length: 1.0 },
                    curve(600.0, 0.0),
                ],
                "section 2: the transition of 1 m is shorter than the wheelbase 2.148 m",
            ),
            (
                vec![Section::Transition { length: 10.0 }, curve(600.0, 0.0)],
                "section 1: a transition needs a curve or a straight on each side",
            ),
            (vec![], "the track has no section"),
        ] {
            let error = Alignment::new(&sections, WHEELBASE).unwrap_err();
            assert_eq!(error.to_string(), message);
        }
    }
}
