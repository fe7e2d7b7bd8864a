//! The track options of the commands that run the bogie: a track file, or the common
//! case of a straight, a transition and a curve that goes on (`docs/track.md`); checked
//! by the engine's [`TrackOptions`], as the FMU's parameters are.

use std::path::PathBuf;

use clap::Args;

use cooperrider_bogie::bogie::track_following::TrackFollowing;
use cooperrider_bogie::simulation::track_setup::{TrackOptions, COMMAND_LINE};
use cooperrider_bogie::Parameters;

#[derive(Args)]
pub(super) struct TrackArgs {
    /// Run on the track described in FILE.json (docs/track.md: straights, transitions,
    /// curves and their cant). Without a track option, the spec's straight, perfect track.
    #[arg(long, value_name = "FILE.json", conflicts_with = "curve_radius")]
    track: Option<PathBuf>,
    #[command(flatten)]
    curve: CurveArgs,
    /// A transition of L m (a clothoid with a linear cant ramp) before the curve, after
    /// the straight; at least the wheelbase 2b [default: 0, none].
    #[arg(long, value_name = "L", requires = "curve_radius")]
    transition: Option<f64>,
    /// A straight of L m before the transition or the curve [default: 0, none].
    #[arg(long, value_name = "L", requires = "curve_radius")]
    straight: Option<f64>,
    /// The bogie frame's distance along the track at the start (the wagon's: its car
    /// body's centre) [m] [default: 0].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    track_start: Option<f64>,
    /// The track's irregularities: measured rows from FILE.csv (docs/track.md: s, lateral,
    /// vertical, cross_level, gauge [m]) or generated from the spectrum in FILE.json; on
    /// the track's alignment or, without one, on the straight.
    #[arg(long, value_name = "FILE.csv|FILE.json")]
    irregularities: Option<PathBuf>,
    /// The seed of irregularities generated from a spectrum (FILE.json), in place of the
    /// file's [default: the file's, or 0].
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
}

impl TrackArgs {
    /// The track these options describe, for a bogie of `params` starting at
    /// `start_time`; `None` for the spec's straight, perfect track.
    pub(super) fn track(
        &self,
        params: &Parameters,
        start_time: f64,
    ) -> Result<Option<TrackFollowing>, String> {
        TrackOptions {
            file: self.track.clone(),
            transition: self.transition.unwrap_or(0.0),
            straight: self.straight.unwrap_or(0.0),
            start: self.track_start,
            irregularities: self.irregularities.clone(),
            seed: self.seed,
            ..self.curve.options()
        }
        .following(&COMMAND_LINE, params, start_time)
    }
}

/// A curve: on its own (`bogie stability`, `bogie bifurcation`) a constant curve, the
/// same at every distance, about whose curving state the analyses run.
#[derive(Args)]
pub(super) struct CurveArgs {
    /// A curve of radius R [m], R > 0 turning left (towards +y), R < 0 right: for
    /// `simulate` and `curving` after --straight and --transition and going on, for
    /// `stability` and `bifurcation` the same at every distance.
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
}

impl CurveArgs {
    fn options(&self) -> TrackOptions {
        TrackOptions {
            curve_radius: self.curve_radius,
            cant: self.cant.unwrap_or(0.0),
            ..TrackOptions::default()
        }
    }

    /// The curve for a JSON report: `{"radius": R, "cant": PHI}`, or null on the
    /// straight.
    pub(super) fn json(&self) -> serde_json::Value {
        self.curve_radius.map_or(
            serde_json::Value::Null,
            |radius| serde_json::json!({"radius": radius, "cant": self.cant.unwrap_or(0.0)}),
        )
    }

    /// The constant curve; `None` for the spec's track.
    pub(super) fn track(&self, params: &Parameters) -> Result<Option<TrackFollowing>, String> {
        self.options().following(&COMMAND_LINE, params, 0.0)
    }
}
