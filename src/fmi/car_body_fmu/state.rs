//! The car body's part of a serialized FMU state: its settings and its run.

use std::sync::Arc;

use crate::bogie::car_body_port::CarBodyLoads;
use crate::bogie::track_following::TrackFollowing;
use crate::fmi::fmu_state::{
    read_alignment, read_speed, write_alignment, write_speed, Reader, StateError, Writer,
};
use crate::fmi::model::{FmuStatePayload, Services};
use crate::vehicle::car_body::{CarBodyParameters, CAR_BODY_STATES};
use crate::vehicle::track_following::CarBodyOnTrack;

use super::bindings::{CarBodySettings, LOADS};
use super::CarBodyRun;

fn read_params(r: &mut Reader) -> Result<CarBodyParameters, StateError> {
    let [mass, i_x, i_y, i_z, l, h_c] = r.f64s::<6>()?;
    let params = CarBodyParameters {
        mass,
        i_x,
        i_y,
        i_z,
        l,
        h_c,
    };
    params.validate().map_err(|e| e.to_string())?;
    Ok(params)
}

/// The car-body FMU's part of a serialized FMU state.
pub struct CarBodyState;

impl FmuStatePayload for CarBodyState {
    const MAGIC: &'static [u8; 8] = b"CCARBODY";
    const FORMAT: u32 = 2;
    type Settings = CarBodySettings;
    type Run = CarBodyRun;
    type Cache = ();
    type Saved = CarBodyRun;

    fn write_settings(w: &mut Writer, settings: &CarBodySettings) {
        w.f64s(&settings.params.values());
        w.f64s(&settings.start);
        for load in &settings.loads {
            w.f64s(&load.values());
        }
        w.f64(settings.speed);
        w.f64s(&settings.track);
        w.str(&settings.track_file);
    }

    fn read_settings(r: &mut Reader) -> Result<CarBodySettings, StateError> {
        let params = read_params(r)?;
        let start = r.f64s::<5>()?;
        let loads = [
            CarBodyLoads::from_values(r.f64s::<LOADS>()?),
            CarBodyLoads::from_values(r.f64s::<LOADS>()?),
        ];
        let speed = r.f64()?;
        let track = r.f64s::<9>()?;
        let track_file = r.str()?;
        let finite = start.iter().chain(&track).all(|v| v.is_finite())
            && speed.is_finite()
            && loads
                .iter()
                .all(|l| l.values().iter().all(|v| v.is_finite()));
        if !finite {
            return Err("a stored setting is not finite".into());
        }
        Ok(CarBodySettings {
            params,
            start,
            loads,
            speed,
            track,
            track_file,
        })
    }

    fn save(w: &mut Writer, run: &CarBodyRun) {
        w.f64s(&run.params.values());
        w.f64(run.time);
        w.f64s(&run.x);
        // The track itself, not its file: a state restores what it was computed on.
        w.bool(run.on_track.is_some());
        if let Some(on_track) = &run.on_track {
            write_alignment(w, &on_track.track.alignment);
            w.f64s(&[on_track.track.origin_distance, on_track.track.origin_time]);
            write_speed(w, &on_track.speed);
            w.f64s(&[on_track.height, on_track.g]);
        }
    }

    fn read_saved(r: &mut Reader) -> Result<CarBodyRun, StateError> {
        let params = read_params(r)?;
        let time = r.f64()?;
        let x = r.f64s::<CAR_BODY_STATES>()?;
        let on_track = if r.bool()? {
            let alignment = read_alignment(r)?;
            let [origin_distance, origin_time] = r.f64s::<2>()?;
            let speed = read_speed(r)?;
            let [height, g] = r.f64s::<2>()?;
            Some(CarBodyOnTrack {
                track: TrackFollowing {
                    alignment: Arc::new(alignment),
                    origin_distance,
                    origin_time,
                    car_body_share: false,
                    rails: None,
                },
                speed,
                height,
                g,
            })
        } else {
            None
        };
        let run = CarBodyRun {
            params,
            time,
            x,
            on_track,
        };
        run.check()?;
        Ok(run)
    }

    fn restore(
        _: Services<()>,
        _: &CarBodySettings,
        saved: CarBodyRun,
    ) -> Result<CarBodyRun, String> {
        Ok(saved)
    }
}
