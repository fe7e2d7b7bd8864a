//! The track options of the commands that run the bogie: a track file, or the common
//! case of a straight, a transition and a curve that goes on (`docs/track.md`).

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;

use cooperrider_bogie::bogie::track_following::TrackFollowing;
use cooperrider_bogie::support::figure::Figure;
use cooperrider_bogie::track::description::Track;
use cooperrider_bogie::track::{Alignment, MAX_CANT, MIN_RADIUS};
use cooperrider_bogie::Parameters;

#[derive(Args)]
pub(super) struct TrackArgs {
    /// Run on the track described in FILE.json (docs/track.md: straights, transitions,
    /// curves and their cant). Without a track option, the spec's straight, perfect track.
    #[arg(long, value_name = "FILE.json", conflicts_with = "curve_radius")]
    track: Option<PathBuf>,
    /// Run into a curve of radius R [m] that goes on, after --straight and --transition;
    /// R > 0 turns left (towards +y), R < 0 right.
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    curve_radius: Option<f64>,
    /// The curve's cant [rad] (110 mm over the 1.5 m between the rails is 0.0733):
    /// positive raises the outer rail, whichever way the curve turns [default: 0].
    #[arg(
        long,
        value_name = "PHI",
        allow_hyphen_values = true,
        requires = "curve_radius"
    )]
    cant: Option<f64>,
    /// A transition of L m (a clothoid with a linear cant ramp) before the curve, after
    /// the straight; at least the wheelbase 2b [default: 0, none].
    #[arg(long, value_name = "L", requires = "curve_radius")]
    transition: Option<f64>,
    /// A straight of L m before the transition or the curve [default: 0, none].
    #[arg(long, value_name = "L", requires = "curve_radius")]
    straight: Option<f64>,
    /// The bogie frame's distance along the track at the start [m] [default: 0].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    track_start: Option<f64>,
}

impl TrackArgs {
    /// The track these options describe, for a bogie of `params` starting at
    /// `start_time`; `None` for the spec's straight, perfect track.
    pub(super) fn track(
        &self,
        params: &Parameters,
        start_time: f64,
    ) -> Result<Option<TrackFollowing>, String> {
        let wheelbase = 2.0 * params.b;
        let alignment = match (&self.track, self.curve_radius) {
            (Some(path), _) => {
                let track = Track::from_file(path, wheelbase).map_err(|e| e.to_string())?;
                if track.irregularities.is_some() {
                    return Err(format!(
                        "track {}: its irregularities are read, but the contact does not use \
                         measured irregularities yet; remove the \"irregularities\" field to run \
                         on its alignment alone",
                        path.display()
                    ));
                }
                track.alignment
            }
            (None, Some(radius)) => self.curve(radius, wheelbase)?,
            (None, None) => {
                if let Some(start) = self.track_start {
                    return Err(format!(
                        "--track-start {}: there is no track to start on; give --track or \
                         --curve-radius",
                        Figure(start)
                    ));
                }
                return Ok(None);
            }
        };
        let start = self.track_start.unwrap_or(0.0);
        if !start.is_finite() {
            return Err(format!("--track-start {}: must be finite", Figure(start)));
        }
        Ok(Some(TrackFollowing {
            alignment: Arc::new(alignment),
            origin_distance: start,
            origin_time: start_time,
            car_body_share: true,
        }))
    }

    /// --straight, --transition, then the curve of `radius` and --cant.
    fn curve(&self, radius: f64, wheelbase: f64) -> Result<Alignment, String> {
        let cant = self.cant.unwrap_or(0.0);
        let transition = self.transition.unwrap_or(0.0);
        let straight = self.straight.unwrap_or(0.0);
        let refuse = |option: &str, value: f64, why: &str| {
            Err(format!("--{option} {}: {why}", Figure(value)))
        };
        if !(radius.is_finite() && radius.abs() >= MIN_RADIUS) {
            return refuse(
                "curve-radius",
                radius,
                "must be finite and at least 1 m in size (a straight track needs no option)",
            );
        }
        if !(cant.is_finite() && cant.abs() <= MAX_CANT) {
            return refuse("cant", cant, "must be finite and within ±0.2 rad");
        }
        for (option, value) in [("transition", transition), ("straight", straight)] {
            if !(value.is_finite() && value >= 0.0) {
                return refuse(option, value, "must be finite and >= 0 m");
            }
        }
        if transition > 0.0 && transition < wheelbase {
            return refuse(
                "transition",
                transition,
                &format!("is shorter than the wheelbase 2b = {} m", Figure(wheelbase)),
            );
        }
        if transition > 0.0 && straight == 0.0 {
            return refuse(
                "transition",
                transition,
                "needs a --straight before it (its curvature and cant start from a straight's)",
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
        .map_err(|e| format!("the track of --curve-radius: {e}"))
    }
}
