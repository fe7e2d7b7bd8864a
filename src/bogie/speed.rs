//! The running speed V(t) (spec `bogie-model.md`, "Velocity").

use crate::support::figure::Figure;

/// The lowest speed of the model's valid range [m/s]. The model accepts any V > 0, but
/// its creepages divide by V (spec, "Creep force"): below walking pace the creep forces
/// act as dampers of strength ∝ 1/V, the quasi-static creep theory no longer describes
/// rolling, and an explicit integrator's steps shrink in proportion to V. Below it the
/// command line and the FMU warn.
pub const LOWEST_VALID_SPEED: f64 = 1.0;

/// V(t) = V0 + V̇0 (t − t0) + a_ramp · max(0, t − t_ramp).
///
/// The spec's ramp is V0 + a_ramp · max(0, t − t_ramp); the optional linear term
/// V̇0 (t − t0) lets a co-simulation master hand over the derivative of a speed input
/// for the current communication step (it is zero otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedProfile {
    /// V0 [m/s].
    pub initial: f64,
    /// V̇0 [m/s²], applied from `rate_origin` on.
    pub rate: f64,
    /// t0 \[s\].
    pub rate_origin: f64,
    /// a_ramp [m/s²].
    pub ramp_acceleration: f64,
    /// t_ramp \[s\].
    pub ramp_start: f64,
}

impl SpeedProfile {
    /// A constant speed.
    pub fn constant(speed: f64) -> Self {
        Self {
            initial: speed,
            rate: 0.0,
            rate_origin: 0.0,
            ramp_acceleration: 0.0,
            ramp_start: 0.0,
        }
    }

    /// An FMU's speed input `speed` with the master's derivative `rate` over a step from
    /// `origin`, and the ramp's parameters. Without a derivative the origin is
    /// irrelevant and left at 0, so that an unchanged input gives an unchanged profile
    /// (and the integrator is not restarted).
    pub fn of_input(
        speed: f64,
        rate: f64,
        origin: f64,
        ramp_acceleration: f64,
        ramp_start: f64,
    ) -> Self {
        Self {
            initial: speed,
            rate,
            rate_origin: if rate == 0.0 { 0.0 } else { origin },
            ramp_acceleration,
            ramp_start,
        }
    }

    /// The spec's ramp: constant `speed` until `start`, then changing at `acceleration`.
    pub fn ramp(speed: f64, acceleration: f64, start: f64) -> Self {
        Self {
            ramp_acceleration: acceleration,
            ramp_start: start,
            ..Self::constant(speed)
        }
    }

    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.initial
            + self.rate * (t - self.rate_origin)
            + self.ramp_acceleration * (t - self.ramp_start).max(0.0)
    }

    /// dV/dt at `t` (the ramp's kink counted from its start on).
    #[inline]
    pub fn rate_at(&self, t: f64) -> f64 {
        self.rate
            + if t > self.ramp_start {
                self.ramp_acceleration
            } else {
                0.0
            }
    }

    /// The distance run from `from` to `to`, ∫ V dt, exactly for the piecewise-linear V.
    #[inline]
    pub fn distance(&self, from: f64, to: f64) -> f64 {
        if self.rate == 0.0 && self.ramp_acceleration == 0.0 {
            return self.initial * (to - from);
        }
        let ramp = |t: f64| (t - self.ramp_start).max(0.0).powi(2);
        let rate = |t: f64| (t - self.rate_origin).powi(2);
        self.initial * (to - from)
            + 0.5 * self.rate * (rate(to) - rate(from))
            + 0.5 * self.ramp_acceleration * (ramp(to) - ramp(from))
    }

    /// The first time in (from, to] at which V(t) ≤ 0, if any: V(t) is piecewise linear
    /// (kinks at `ramp_start`), so each piece is checked at its ends.
    pub fn first_non_positive(&self, from: f64, to: f64) -> Option<f64> {
        let kink = if self.ramp_start > from && self.ramp_start < to {
            self.ramp_start
        } else {
            from
        };
        for pair in [[from, kink], [kink, to]] {
            let (a, b) = (pair[0], pair[1]);
            let (va, vb) = (self.at(a), self.at(b));
            if va <= 0.0 {
                return Some(a);
            }
            if vb <= 0.0 {
                // Linear on [a, b]: the zero crossing.
                return Some(a + (b - a) * va / (va - vb));
            }
        }
        None
    }

    /// Every field finite and the initial speed positive.
    pub fn validate(&self) -> Result<(), String> {
        let fields = [
            ("speed", self.initial),
            ("speed rate", self.rate),
            ("speed rate origin", self.rate_origin),
            ("ramp acceleration", self.ramp_acceleration),
            ("ramp start time", self.ramp_start),
        ];
        for (name, value) in fields {
            if !value.is_finite() {
                return Err(format!("{name} = {} must be finite", Figure(value)));
            }
        }
        if self.initial <= 0.0 {
            return Err(format!(
                "speed = {} m/s must be > 0 (the creepages divide by V)",
                Figure(self.initial)
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance is the integral of the speed (the trapezoidal rule, exact on each
    /// linear piece, with the kink at the ramp's start as a node), and the rate its slope.
    #[test]
    fn the_distance_integrates_the_speed() {
        let profile = SpeedProfile {
            rate: 0.3,
            rate_origin: 0.5,
            ..SpeedProfile::ramp(40.0, 2.0, 1.5)
        };
        let trapezoid = |a: f64, b: f64| 0.5 * (b - a) * (profile.at(a) + profile.at(b));
        let whole = trapezoid(0.25, 1.5) + trapezoid(1.5, 3.0);
        assert!((profile.distance(0.25, 3.0) - whole).abs() < 1e-12 * whole);
        assert_eq!(SpeedProfile::constant(135.0).distance(1.0, 3.0), 270.0);
        assert_eq!(profile.rate_at(1.0), 0.3);
        assert_eq!(profile.rate_at(2.0), 2.3);
    }

    #[test]
    fn ramp_follows_the_spec_formula() {
        let v = SpeedProfile::ramp(135.0, -3.0, 15.0);
        assert_eq!(v.at(0.0), 135.0);
        assert_eq!(v.at(15.0), 135.0);
        assert_eq!(v.at(20.0), 120.0);
        assert_eq!(SpeedProfile::constant(40.0).at(1e3), 40.0);
        let with_rate = SpeedProfile {
            rate: 2.0,
            rate_origin: 1.0,
            ..SpeedProfile::constant(10.0)
        };
        assert_eq!(with_rate.at(1.5), 11.0);
    }

    #[test]
    fn finds_where_the_speed_reaches_zero() {
        // 10 m/s held until 2 s, then −4 m/s²: zero at 4.5 s.
        let v = SpeedProfile::ramp(10.0, -4.0, 2.0);
        assert_eq!(v.first_non_positive(0.0, 4.0), None);
        assert_eq!(v.first_non_positive(0.0, 5.0), Some(4.5));
        assert_eq!(v.first_non_positive(4.0, 5.0), Some(4.5));
        assert_eq!(v.first_non_positive(4.5, 5.0), Some(4.5));
        // A derivative of the input: 1 m/s falling at 2 m/s² from t0 = 1 s.
        let d = SpeedProfile {
            rate: -2.0,
            rate_origin: 1.0,
            ..SpeedProfile::constant(1.0)
        };
        assert_eq!(d.first_non_positive(1.0, 1.4), None);
        assert_eq!(d.first_non_positive(1.0, 2.0), Some(1.5));
        assert_eq!(
            SpeedProfile::constant(40.0).first_non_positive(0.0, 1e9),
            None
        );
    }

    #[test]
    fn rejects_non_positive_and_non_finite() {
        assert!(SpeedProfile::constant(0.0).validate().is_err());
        assert!(SpeedProfile::constant(-1.0).validate().is_err());
        assert!(SpeedProfile::constant(f64::NAN).validate().is_err());
        assert!(SpeedProfile::ramp(10.0, f64::INFINITY, 0.0)
            .validate()
            .unwrap_err()
            .contains("ramp acceleration"));
        assert!(SpeedProfile::constant(1.0).validate().is_ok());
    }
}
