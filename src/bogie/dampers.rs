//! Nonlinear secondary dampers (`docs/vehicle.md`, "Nonlinear dampers"): each of the
//! spec's linear laws D1 (each vertical damper), D2 (each lateral damper) and D3 (the
//! frame's yaw damper) may be replaced by a force–velocity curve, from a table of points
//! or a blow-off law, odd in the velocity. The spec's primary suspension has no dampers,
//! so there is none to replace there.
//!
//! A curve is a damper's: it passes through the origin, its force never falls as the
//! velocity grows (so that it always dissipates, and the motion stays well posed), and
//! beyond its last point it goes on with its last slope.

use std::path::Path;

use serde_json::Value;

use crate::support::figure::Figure;
use crate::support::json_fields::{known, number, object, FieldError};
use crate::support::text_file;

/// A damper's force against its velocity, for v ≥ 0 (F(−v) = −F(v)): the points
/// `(v, F)` from (0, 0), then `final_slope` beyond the last.
#[derive(Debug, Clone, PartialEq)]
pub struct DamperCurve {
    points: Vec<(f64, f64)>,
    final_slope: f64,
}

impl DamperCurve {
    /// The curve through `points` (from (0, 0), the velocities increasing, the forces
    /// not falling), going on with the last segment's slope; an error saying which point
    /// breaks which rule.
    pub fn table(points: &[(f64, f64)]) -> Result<Self, String> {
        if points.len() < 2 {
            return Err(format!(
                "has {} point{}; a curve needs at least two, from [0, 0]",
                points.len(),
                if points.len() == 1 { "" } else { "s" }
            ));
        }
        if points[0] != (0.0, 0.0) {
            return Err(format!(
                "starts at [{}, {}]; a damper's curve starts at [0, 0]",
                Figure(points[0].0),
                Figure(points[0].1)
            ));
        }
        for (k, pair) in points.windows(2).enumerate() {
            let ((v0, f0), (v1, f1)) = (pair[0], pair[1]);
            if !(v1.is_finite() && f1.is_finite()) {
                return Err(format!("point {}: is not finite", k + 1));
            }
            if !(v1 > v0) {
                return Err(format!(
                    "point {}: velocity {} is not above the one before, {}",
                    k + 1,
                    Figure(v1),
                    Figure(v0)
                ));
            }
            if f1 < f0 {
                return Err(format!(
                    "point {}: force {} falls below the one before, {} (a damper's force \
                     grows with its velocity)",
                    k + 1,
                    Figure(f1),
                    Figure(f0)
                ));
            }
        }
        let n = points.len();
        let ((v0, f0), (v1, f1)) = (points[n - 2], points[n - 1]);
        Ok(Self {
            points: points.to_vec(),
            final_slope: (f1 - f0) / (v1 - v0),
        })
    }

    /// The blow-off law: `damping` up to `velocity`, then `after` (both ≥ 0, the first
    /// above 0).
    pub fn blow_off(damping: f64, velocity: f64, after: f64) -> Result<Self, String> {
        for (name, value, least) in [
            ("damping", damping, "above 0"),
            ("velocity", velocity, "above 0"),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("{name}: {} is not {least}", Figure(value)));
            }
        }
        if !(after.is_finite() && after >= 0.0) {
            return Err(format!("after: {} is not 0 or more", Figure(after)));
        }
        Ok(Self {
            points: vec![(0.0, 0.0), (velocity, damping * velocity)],
            final_slope: after,
        })
    }

    /// The force at velocity `v` (odd in `v`).
    #[inline]
    pub fn force(&self, v: f64) -> f64 {
        let u = v.abs();
        // The segment that holds u: a table is a few points, so a scan costs less than a
        // search; past the last point the final slope.
        let mut k = 1;
        while k < self.points.len() - 1 && self.points[k].0 < u {
            k += 1;
        }
        let ((v0, f0), (v1, f1)) = (self.points[k - 1], self.points[k]);
        let f = if u <= v1 {
            f0 + (f1 - f0) * (u - v0) / (v1 - v0)
        } else {
            f1 + self.final_slope * (u - v1)
        };
        f.copysign(v)
    }

    /// Its points from (0, 0), and its slope beyond the last.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    pub fn final_slope(&self) -> f64 {
        self.final_slope
    }

    /// The curve of [`DamperCurve::points`] and [`DamperCurve::final_slope`] (an FMU
    /// state's), checked as a table is.
    pub fn from_parts(points: &[(f64, f64)], final_slope: f64) -> Result<Self, String> {
        let mut curve = Self::table(points)?;
        if !(final_slope.is_finite() && final_slope >= 0.0) {
            return Err(format!(
                "its slope beyond the last point, {}, is not 0 or more",
                Figure(final_slope)
            ));
        }
        curve.final_slope = final_slope;
        Ok(curve)
    }

    /// Its slope at rest: what the linearised model sees of it.
    pub fn slope_at_rest(&self) -> f64 {
        let (v1, f1) = self.points[1];
        f1 / v1
    }
}

/// The curves replacing the spec's linear dampers, each where given.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SecondaryDampers {
    /// Each of the two vertical dampers (the spec's D1) \[N against m/s\].
    pub vertical: Option<DamperCurve>,
    /// Each of the two lateral dampers (D2) \[N against m/s\].
    pub lateral: Option<DamperCurve>,
    /// The frame's yaw damper (D3) \[N m against rad/s\].
    pub yaw: Option<DamperCurve>,
}

/// The names of the dampers in a file, and what each replaces.
pub const DAMPER_NAMES: [&str; 3] = ["D1", "D2", "D3"];

impl SecondaryDampers {
    /// Reads the dampers' file at `path` (JSON: `{"D2": {"table": [[0, 0], [0.05, 1460],
    /// …]}, "D1": {"blow_off": {"damping": …, "velocity": …, "after": …}}}`); every fault
    /// names the file, the damper and the field.
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let shown = path.display();
        let text = text_file::read_named(path, "dampers")?;
        Self::parse(&text).map_err(|e| format!("dampers {shown}: {e}"))
    }

    /// The dampers' file's text ([`SecondaryDampers::from_file`]); the faults name the
    /// damper and the field, not the file.
    pub fn parse(text: &str) -> Result<Self, String> {
        let value: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        let field = |e: FieldError| e.to_string();
        let top = object(&value, "the file").map_err(field)?;
        known(top, "", &DAMPER_NAMES).map_err(field)?;
        if top.is_empty() {
            return Err(format!(
                "names no damper (give {})",
                DAMPER_NAMES.join(", ")
            ));
        }
        let curve = |name: &str| -> Result<Option<DamperCurve>, String> {
            top.get(name).map(|v| curve(v, name)).transpose()
        };
        Ok(Self {
            vertical: curve("D1")?,
            lateral: curve("D2")?,
            yaw: curve("D3")?,
        })
    }

    /// Whether the file gives the damper named `name` (`D1`, `D2`, `D3`).
    pub fn gives(&self, name: &str) -> bool {
        match name {
            "D1" => self.vertical.is_some(),
            "D2" => self.lateral.is_some(),
            "D3" => self.yaw.is_some(),
            _ => false,
        }
    }
}

/// One damper's curve: `{"table": [[v, F], …]}` or `{"blow_off": {…}}`.
fn curve(value: &Value, name: &str) -> Result<DamperCurve, String> {
    let field = |e: FieldError| e.to_string();
    let map = object(value, name).map_err(field)?;
    let at = format!("{name}.");
    known(map, &at, &["table", "blow_off"]).map_err(field)?;
    match (map.get("table"), map.get("blow_off")) {
        (Some(table), None) => {
            let rows = table
                .as_array()
                .ok_or(format!("{name}.table: is not a list of [velocity, force]"))?;
            let points = rows
                .iter()
                .enumerate()
                .map(|(k, row)| match row.as_array().map(|r| &r[..]) {
                    Some([v, f]) => match (v.as_f64(), f.as_f64()) {
                        (Some(v), Some(f)) => Ok((v, f)),
                        _ => Err(format!("{name}.table[{k}]: is not two numbers")),
                    },
                    _ => Err(format!("{name}.table[{k}]: is not [velocity, force]")),
                })
                .collect::<Result<Vec<_>, _>>()?;
            DamperCurve::table(&points).map_err(|e| format!("{name}.table: {e}"))
        }
        (None, Some(law)) => {
            let law = object(law, &format!("{name}.blow_off")).map_err(field)?;
            let at = format!("{name}.blow_off.");
            known(law, &at, &["damping", "velocity", "after"]).map_err(field)?;
            let value = |key: &str| number(law, &at, key).map_err(field);
            DamperCurve::blow_off(value("damping")?, value("velocity")?, value("after")?)
                .map_err(|e| format!("{name}.blow_off.{e}"))
        }
        _ => Err(format!(
            "{name}: give either \"table\" or \"blow_off\", once"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_is_odd_through_its_points_and_goes_on_with_its_last_slope() {
        let curve = DamperCurve::table(&[(0.0, 0.0), (0.1, 2000.0), (0.3, 2600.0)]).unwrap();
        assert_eq!(curve.force(0.0), 0.0);
        assert_eq!(curve.force(0.05), 1000.0);
        assert_eq!(curve.force(-0.05), -1000.0);
        assert!((curve.force(0.2) - 2300.0).abs() < 1e-9);
        assert!((curve.force(0.5) - 3200.0).abs() < 1e-9);
        assert_eq!(curve.slope_at_rest(), 20_000.0);
        let law = DamperCurve::blow_off(29.2e3, 0.08, 5e3).unwrap();
        assert!((law.force(0.04) - 1168.0).abs() < 1e-9);
        assert!((law.force(-0.18) + (2336.0 + 500.0)).abs() < 1e-9);
        // Power F·v is never negative: the curve dissipates at every velocity.
        for k in -100..=100 {
            let v = k as f64 * 0.01;
            assert!(law.force(v) * v >= 0.0 && curve.force(v) * v >= 0.0, "{v}");
        }
    }

    #[test]
    fn every_fault_of_a_dampers_file_names_the_damper_and_the_field() {
        let fault = |text: &str| SecondaryDampers::parse(text).unwrap_err();
        assert!(fault(r#"{"D4": {}}"#).contains("D4: is not a field here"));
        assert!(fault("{}").contains("names no damper"));
        assert!(fault(r#"{"D2": {"table": [[0, 0]]}}"#).contains("D2.table: has 1 point"));
        assert!(fault(r#"{"D2": {"table": [[0, 5], [1, 6]]}}"#).contains("starts at [0, 5]"));
        assert!(
            fault(r#"{"D2": {"table": [[0, 0], [0.1, 10], [0.1, 20]]}}"#)
                .contains("D2.table: point 2: velocity 0.1 is not above")
        );
        assert!(fault(r#"{"D1": {"table": [[0, 0], [0.1, 10], [0.2, 5]]}}"#)
            .contains("D1.table: point 2: force 5 falls below"));
        assert!(fault(r#"{"D1": {"table": [[0, 0], [0.1]]}}"#).contains("D1.table[1]:"));
        assert!(
            fault(r#"{"D3": {"blow_off": {"damping": 1, "velocity": -1, "after": 0}}}"#)
                .contains("D3.blow_off.velocity: -1 is not above 0")
        );
        assert!(
            fault(r#"{"D3": {"blow_off": {"damping": 1, "velocity": 1}}}"#)
                .contains("D3.blow_off.after: is missing")
        );
        assert!(fault(r#"{"D3": {"table": [], "blow_off": {}}}"#).contains("either"));
        let ok = SecondaryDampers::parse(r#"{"D2": {"table": [[0, 0], [0.1, 2920]]}}"#).unwrap();
        assert!(ok.gives("D2") && !ok.gives("D1") && ok.vertical.is_none());
    }
}
