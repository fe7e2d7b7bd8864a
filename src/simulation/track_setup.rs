//! The track a run is set up on, as the command line's options and the FMU's parameters
//! give it (`docs/track.md`, "The command line", "The FMU"): a track file, or the common
//! case of a straight, a transition and a curve that goes on; checked in one place, each
//! fault named in the caller's own terms.

use std::path::PathBuf;
use std::sync::Arc;

use crate::bogie::params::Parameters;
use crate::bogie::track_following::{GivenRails, RailSource, TrackFollowing};
use crate::support::figure::Figure;
use crate::track::description::Track;
use crate::track::generated::geometry_from_file;
use crate::track::{Alignment, MAX_CANT, MIN_RADIUS};

/// The track options; `None` and zeros for the spec's straight, perfect track.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrackOptions {
    /// A track file (JSON).
    pub file: Option<PathBuf>,
    /// The curve of the common case \[m\], signed (> 0 turns left).
    pub curve_radius: Option<f64>,
    /// Its cant \[rad\], positive raising the outer rail whichever way it turns.
    pub cant: f64,
    /// The transition before the curve and the straight before that \[m\]; 0: none.
    pub transition: f64,
    pub straight: f64,
    /// The frame's distance along the track at the start \[m\].
    pub start: Option<f64>,
    /// A file of measured irregularities (CSV), on the track's alignment or, without
    /// one, on the straight.
    pub irregularities: Option<PathBuf>,
    /// The seed of generated irregularities, in place of their file's.
    pub seed: Option<u64>,
}

/// What the caller calls each option, for its messages.
#[derive(Debug, Clone, Copy)]
pub struct OptionNames {
    pub file: &'static str,
    pub curve_radius: &'static str,
    pub cant: &'static str,
    pub transition: &'static str,
    pub straight: &'static str,
    pub start: &'static str,
    pub irregularities: &'static str,
    /// Between a name and its value: " " on the command line, " = " in the FMU.
    pub equals: &'static str,
}

/// The command line's names.
pub const COMMAND_LINE: OptionNames = OptionNames {
    file: "--track",
    curve_radius: "--curve-radius",
    cant: "--cant",
    transition: "--transition",
    straight: "--straight",
    start: "--track-start",
    irregularities: "--irregularities",
    equals: " ",
};

/// The FMU's parameter names.
pub const FMU_PARAMETERS: OptionNames = OptionNames {
    file: "track",
    curve_radius: "curve_radius",
    cant: "cant",
    transition: "transition",
    straight: "straight",
    start: "track_start",
    irregularities: "irregularities",
    equals: " = ",
};

impl TrackOptions {
    /// The options an FMU's track parameters give: the `track` file's path (empty:
    /// none) and `curve_radius` (0: none), `cant`, `transition`, `straight`,
    /// `track_start`.
    pub fn of_fmu(file: &str, [radius, cant, transition, straight, start]: [f64; 5]) -> Self {
        Self {
            file: (!file.is_empty()).then(|| PathBuf::from(file)),
            curve_radius: (radius != 0.0).then_some(radius),
            cant,
            transition,
            straight,
            start: Some(start),
            irregularities: None,
            seed: None,
        }
    }

    /// The track for a bogie of `params` starting at `start_time`; `None` for the spec's
    /// straight, perfect track. Every fault is named with `names`.
    pub fn following(
        &self,
        names: &OptionNames,
        params: &Parameters,
        start_time: f64,
    ) -> Result<Option<TrackFollowing>, String> {
        self.following_with_wheelbase(names, 2.0 * params.b, start_time)
    }

    /// [`Self::following`] for a body whose transitions are bounded by `wheelbase`
    /// \[m\] (0: by nothing, for the car body, whose bogies bound them).
    pub fn following_with_wheelbase(
        &self,
        names: &OptionNames,
        wheelbase: f64,
        start_time: f64,
    ) -> Result<Option<TrackFollowing>, String> {
        let named = |name: &str, value: f64| format!("{name}{}{}", names.equals, Figure(value));
        let mut rails = match &self.irregularities {
            Some(path) => Some(RailSource::Geometry(Arc::new(
                geometry_from_file(path, self.seed)
                    .map_err(|e| format!("{}: {e}", names.irregularities))?,
            ))),
            None => None,
        };
        let alignment = match (&self.file, self.curve_radius) {
            (Some(_), Some(radius)) => {
                return Err(format!(
                    "{}: a track file and {} cannot both be given",
                    named(names.curve_radius, radius),
                    names.file
                ))
            }
            (Some(path), None) => {
                let track =
                    Track::from_file(path, wheelbase, self.seed).map_err(|e| e.to_string())?;
                if let Some(geometry) = track.irregularities {
                    if rails.is_some() {
                        return Err(format!(
                            "{} and the track file {} both give irregularities; give them once",
                            names.irregularities,
                            path.display()
                        ));
                    }
                    rails = Some(RailSource::Geometry(Arc::new(geometry)));
                }
                track.alignment
            }
            (None, Some(radius)) => self.curve(names, radius, wheelbase)?,
            // Irregularities alone lie on the straight.
            (None, None) if rails.is_some() => {
                self.no_curve_options(names)?;
                Alignment::straight(wheelbase).map_err(|e| e.to_string())?
            }
            (None, None) => {
                self.no_curve_options(names)?;
                if let Some(start) = self.start.filter(|&s| s != 0.0) {
                    return Err(format!(
                        "{}: there is no track to start on; give {} or {}",
                        named(names.start, start),
                        names.file,
                        names.curve_radius
                    ));
                }
                return Ok(None);
            }
        };
        let start = self.start.unwrap_or(0.0);
        if !start.is_finite() {
            return Err(format!("{}: must be finite", named(names.start, start)));
        }
        Ok(Some(TrackFollowing {
            alignment: Arc::new(alignment),
            origin_distance: start,
            origin_time: start_time,
            car_body_share: true,
            rails,
        }))
    }

    /// Refuses the curve's options where there is no curve.
    fn no_curve_options(&self, names: &OptionNames) -> Result<(), String> {
        for (name, value) in [
            (names.cant, self.cant),
            (names.transition, self.transition),
            (names.straight, self.straight),
        ] {
            if value != 0.0 {
                return Err(format!(
                    "{name}{}{}: there is no curve; give {} (or a track file, {})",
                    names.equals,
                    Figure(value),
                    names.curve_radius,
                    names.file
                ));
            }
        }
        Ok(())
    }

    /// The straight, the transition, then the curve of `radius` and the cant.
    fn curve(&self, names: &OptionNames, radius: f64, wheelbase: f64) -> Result<Alignment, String> {
        let refuse = |name: &str, value: f64, why: &str| {
            Err(format!("{name}{}{}: {why}", names.equals, Figure(value)))
        };
        let (cant, transition, straight) = (self.cant, self.transition, self.straight);
        if !(radius.is_finite() && radius.abs() >= MIN_RADIUS) {
            return refuse(
                names.curve_radius,
                radius,
                "must be finite and at least 1 m in size (a straight track needs no curve)",
            );
        }
        if !(cant.is_finite() && cant.abs() <= MAX_CANT) {
            return refuse(names.cant, cant, "must be finite and within ±0.2 rad");
        }
        for (name, value) in [(names.transition, transition), (names.straight, straight)] {
            if !(value.is_finite() && value >= 0.0) {
                return refuse(name, value, "must be finite and >= 0 m");
            }
        }
        if transition > 0.0 && transition < wheelbase {
            return refuse(
                names.transition,
                transition,
                &format!("is shorter than the wheelbase 2b = {} m", Figure(wheelbase)),
            );
        }
        if transition > 0.0 && straight == 0.0 {
            return refuse(
                names.transition,
                transition,
                &format!(
                    "needs a {} before it (its curvature and cant start from a straight's)",
                    names.straight
                ),
            );
        }
        // The cant leans into the curve: φ_t takes κ's sign (docs/track.md, "Signs").
        Alignment::curve(
            straight,
            transition,
            radius,
            radius.signum() * cant,
            wheelbase,
        )
        .map_err(|e| format!("the track of {}: {e}", names.curve_radius))
    }
}

/// `track` with the rails a master gives (`docs/track.md`, eq. (I1)): on the design track
/// where they are all zero, and on the straight where there is no track. A track whose
/// file gives irregularities takes no rails besides.
pub fn with_given_rails(
    track: Option<TrackFollowing>,
    given: GivenRails,
    params: &Parameters,
) -> Result<Option<TrackFollowing>, String> {
    let perfect = given.is_perfect();
    match track {
        Some(TrackFollowing {
            rails: Some(RailSource::Geometry(_)),
            ..
        }) if !perfect => Err(
            "the rail inputs are not zero on a track whose file gives irregularities; give \
             the rails one way"
                .to_string(),
        ),
        Some(
            track @ TrackFollowing {
                rails: Some(RailSource::Geometry(_)),
                ..
            },
        ) => Ok(Some(track)),
        Some(track) => Ok(Some(TrackFollowing {
            rails: (!perfect).then_some(RailSource::Given(given)),
            ..track
        })),
        None if perfect => Ok(None),
        None => {
            let wheelbase = 2.0 * params.b;
            let straight = Alignment::straight(wheelbase).map_err(|e| e.to_string())?;
            Ok(Some(TrackFollowing {
                alignment: Arc::new(straight),
                origin_distance: 0.0,
                origin_time: given.time,
                car_body_share: true,
                rails: Some(RailSource::Given(given)),
            }))
        }
    }
}
