//! Running-safety figures of a run in the manner of EN 14363:2016 (`docs/track.md`,
//! "Running-safety figures"): per wheel the largest |Y/Q| as a 2 m sliding mean, per
//! wheelset the largest |Σ Y| as a 2 m sliding mean against Prud'homme's limit
//! α (10 kN + 2 Q0 / 3), and the largest rms of Σ Y over 100 m sliding windows (about
//! the window's mean) against half that limit, the standard's stability criterion.
//!
//! Where this departs from the standard: the sliding means and the rms are over the
//! run's output samples (equally spaced in time: in distance at constant speed), without
//! the standard's low-pass filter of the quasi-static quantities or the band-pass
//! filter about the hunting frequency of the rms; the rms is taken about the window's
//! own mean, which removes the quasi-static part the band-pass filter would.

use std::collections::VecDeque;
use std::fmt;

use crate::support::figure::Rounded;

/// The window of the quasi-static figures \[m\]: EN 14363's 2 m sliding means.
pub const MEAN_WINDOW: f64 = 2.0;
/// The window of the stability criterion \[m\]: EN 14363's 100 m.
pub const RMS_WINDOW: f64 = 100.0;
/// The limit of the 2 m mean of Y/Q against flange climbing in curves of R ≥ 250 m, 0.8
/// (EN 14363).
pub const Y_OVER_Q_LIMIT: f64 = 0.8;

/// Prud'homme's limit of the lateral track-shifting force Σ Y \[N\] for a static wheel
/// load `q0` \[N\]: α (10 kN + 2 Q0 / 3), α = 1 for locomotives and passenger vehicles,
/// 0.85 for freight wagons (EN 14363).
pub fn prudhomme_limit(alpha: f64, q0: f64) -> f64 {
    alpha * (10e3 + 2.0 * q0 / 3.0)
}

/// A sliding window over distance: its samples' sum and sum of squares.
#[derive(Debug, Clone, Default)]
struct Window {
    width: f64,
    samples: VecDeque<(f64, f64)>,
    sum: f64,
    squares: f64,
    /// The first sample's distance: the window is full once the run has covered it.
    first: Option<f64>,
}

impl Window {
    fn new(width: f64) -> Self {
        Self {
            width,
            ..Self::default()
        }
    }

    /// Takes the sample (s, v); the window's (mean, rms about the mean) once it covers
    /// its whole width.
    fn push(&mut self, s: f64, v: f64) -> Option<(f64, f64)> {
        let first = *self.first.get_or_insert(s);
        self.samples.push_back((s, v));
        self.sum += v;
        self.squares += v * v;
        while let Some(&(old, value)) = self.samples.front() {
            if old > s - self.width {
                break;
            }
            self.samples.pop_front();
            self.sum -= value;
            self.squares -= value * value;
        }
        if s - first < self.width {
            return None;
        }
        let n = self.samples.len() as f64;
        let mean = self.sum / n;
        let variance = (self.squares / n - mean * mean).max(0.0);
        Some((mean, variance.sqrt()))
    }
}

/// The largest value seen and where.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Largest {
    pub value: f64,
    /// The distance at the window's end \[m\].
    pub at: f64,
}

impl Largest {
    fn take(&mut self, value: f64, at: f64) {
        if value > self.value {
            *self = Largest { value, at };
        }
    }
}

/// The running-safety figures of a run of `wheels.len()` wheels and `wheelsets.len()`
/// wheelsets, sample by sample.
#[derive(Debug, Clone)]
pub struct RunningSafety {
    wheels: Vec<String>,
    wheelsets: Vec<String>,
    limit: f64,
    quotient_means: Vec<Window>,
    force_means: Vec<Window>,
    force_rms: Vec<Window>,
    /// The largest |2 m mean| of each wheel's Y/Q, each wheelset's Σ Y, and the largest
    /// 100 m rms of each wheelset's Σ Y.
    pub quotients: Vec<Option<Largest>>,
    pub forces: Vec<Option<Largest>>,
    pub rms: Vec<Option<Largest>>,
    /// The distance covered \[m\].
    pub distance: f64,
    /// The first sample's distance \[m\].
    start: Option<f64>,
}

impl RunningSafety {
    /// The figures for `wheels` and `wheelsets`, Σ Y judged against Prud'homme's limit
    /// with `alpha` and the static wheel load `q0` \[N\].
    pub fn new(wheels: Vec<String>, wheelsets: Vec<String>, alpha: f64, q0: f64) -> Self {
        let (n, m) = (wheels.len(), wheelsets.len());
        Self {
            quotient_means: vec![Window::new(MEAN_WINDOW); n],
            force_means: vec![Window::new(MEAN_WINDOW); m],
            force_rms: vec![Window::new(RMS_WINDOW); m],
            quotients: vec![None; n],
            forces: vec![None; m],
            rms: vec![None; m],
            wheels,
            wheelsets,
            limit: prudhomme_limit(alpha, q0),
            distance: 0.0,
            start: None,
        }
    }

    /// Prud'homme's limit of Σ Y \[N\].
    pub fn limit(&self) -> f64 {
        self.limit
    }

    /// One sample at distance `s`: each wheel's Y/Q and each wheelset's Σ Y.
    pub fn sample(&mut self, s: f64, quotients: &[f64], forces: &[f64]) {
        self.distance = s - *self.start.get_or_insert(s);
        for (k, &q) in quotients.iter().enumerate() {
            if let Some((mean, _)) = self.quotient_means[k].push(s, q) {
                self.quotients[k]
                    .get_or_insert_with(Largest::default)
                    .take(mean.abs(), s);
            }
        }
        for (k, &f) in forces.iter().enumerate() {
            if let Some((mean, _)) = self.force_means[k].push(s, f) {
                self.forces[k]
                    .get_or_insert_with(Largest::default)
                    .take(mean.abs(), s);
            }
            if let Some((_, rms)) = self.force_rms[k].push(s, f) {
                self.rms[k]
                    .get_or_insert_with(Largest::default)
                    .take(rms, s);
            }
        }
    }

    /// The largest of `figures` and whose it is.
    fn worst<'a>(figures: &[Option<Largest>], names: &'a [String]) -> Option<(Largest, &'a str)> {
        figures
            .iter()
            .zip(names)
            .filter_map(|(f, n)| f.map(|f| (f, n.as_str())))
            .fold(None, |best: Option<(Largest, &str)>, (f, n)| match best {
                Some((b, _)) if b.value >= f.value => best,
                _ => Some((f, n)),
            })
    }
}

impl fmt::Display for RunningSafety {
    /// One line: each figure against its limit, or that the run was too short for it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let short = |window: f64| {
            format!(
                "the run covered {} m, less than {window} m",
                Rounded(self.distance, 1)
            )
        };
        let quotient = match Self::worst(&self.quotients, &self.wheels) {
            Some((q, n)) => format!(
                "Y/Q (2 m mean) {} ({n}, s = {} m) against {Y_OVER_Q_LIMIT}",
                Rounded(q.value, 3),
                Rounded(q.at, 1)
            ),
            None => format!("Y/Q (2 m mean): {}", short(MEAN_WINDOW)),
        };
        let kn = |v: f64| Rounded(v * 1e-3, 2);
        let force = match Self::worst(&self.forces, &self.wheelsets) {
            Some((q, n)) => format!(
                "Σ Y (2 m mean) {} kN ({n}, s = {} m) against Prud'homme's {} kN",
                kn(q.value),
                Rounded(q.at, 1),
                kn(self.limit)
            ),
            None => format!("Σ Y (2 m mean): {}", short(MEAN_WINDOW)),
        };
        let rms = match Self::worst(&self.rms, &self.wheelsets) {
            Some((q, n)) => format!(
                "rms of Σ Y (100 m) {} kN ({n}, s = {} m) against {} kN",
                kn(q.value),
                Rounded(q.at, 1),
                kn(self.limit / 2.0)
            ),
            None => format!("rms of Σ Y (100 m): {}", short(RMS_WINDOW)),
        };
        write!(f, "{quotient}; {force}; {rms}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(prefix: &str, n: usize) -> Vec<String> {
        (0..n).map(|k| format!("{prefix}{k}")).collect()
    }

    /// The standard's limit for this bogie's static wheel load, 66.6 kN: 54.4 kN (α = 1).
    #[test]
    fn prudhommes_limit_for_the_specs_wheel_load() {
        let q0 = 13_578.45 * 9.81 / 2.0;
        assert!((prudhomme_limit(1.0, q0) - (10e3 + 2.0 * q0 / 3.0)).abs() < 1e-9);
        assert!((prudhomme_limit(1.0, q0) * 1e-3 - 54.40).abs() < 0.01);
        assert!((prudhomme_limit(0.85, q0) - 0.85 * prudhomme_limit(1.0, q0)).abs() < 1e-9);
    }

    /// A constant force's 2 m mean is itself and its rms 0; a sine's rms over whole
    /// periods is its amplitude / √2; a step is seen in the mean only once the window
    /// holds it; nothing is reported before the run covers a window.
    #[test]
    fn sliding_means_and_rms_over_distance() {
        let mut safety = RunningSafety::new(names("w", 1), names("ws", 1), 1.0, 66e3);
        // 0.1 m spacing; Σ Y = 5 kN + 2 kN sin(2π s / 10 m); Y/Q steps from 0.1 to 0.5 at 150 m.
        for k in 0..=3000 {
            let s = 0.1 * k as f64;
            let force = 5e3 + 2e3 * (2.0 * std::f64::consts::PI * s / 10.0).sin();
            let quotient = if s < 150.0 { 0.1 } else { 0.5 };
            safety.sample(s, &[quotient], &[force]);
            if s < 1.95 {
                assert_eq!(safety.quotients[0], None, "{s}");
            }
        }
        let rms = safety.rms[0].unwrap().value;
        // Within the 0.1 m samples' sums for the integrals: about 1 N.
        assert!((rms - 2e3 / 2f64.sqrt()).abs() < 2.0, "{rms}");
        // The 2 m mean of the sine: 5 kN + 2 kN · sinc, at most 5 kN + 2 kN · sin(π/5)/(π/5).
        let mean = safety.forces[0].unwrap().value;
        let bound = 5e3 + 2e3 * (std::f64::consts::PI / 5.0).sin() / (std::f64::consts::PI / 5.0);
        assert!((mean - bound).abs() < 2.0, "{mean} against {bound}");
        assert!((safety.quotients[0].unwrap().value - 0.5).abs() < 1e-12);
        assert!(safety.quotients[0].unwrap().at >= 151.9);
        let line = safety.to_string();
        assert!(line.starts_with("Y/Q (2 m mean) 0.500 (w0"), "{line}");
        assert!(line.contains("against Prud'homme's 54.00 kN"), "{line}");
    }

    #[test]
    fn a_short_run_says_it_covered_too_little() {
        let mut safety = RunningSafety::new(names("w", 1), names("ws", 1), 1.0, 66e3);
        for k in 0..=50 {
            safety.sample(0.1 * k as f64, &[0.1], &[1e3]);
        }
        let line = safety.to_string();
        assert!(
            line.contains("rms of Σ Y (100 m): the run covered 5.0 m, less than 100 m"),
            "{line}"
        );
        assert!(line.starts_with("Y/Q (2 m mean) 0.100"), "{line}");
    }
}
