//! `bogie table compare`: per-column deviations of two contact tables and the positions
//! of their contact jumps.

use std::fmt;

use crate::table::{ContactTable, TableRow, COLUMN_NAMES};

/// Lateral half-width of the tread region \[m\].
pub const TREAD: f64 = 0.005;

/// Max and RMS of |A − B| for one column over one region.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deviation {
    pub max: f64,
    pub rms: f64,
    /// y of the largest deviation \[m\].
    pub at: f64,
}

/// Contact jumps as (y before, y after) \[m\].
pub type Jumps = Vec<(f64, f64)>;

#[derive(Debug, Clone)]
pub struct Comparison {
    pub names: (String, String),
    /// Common range of the two tables \[m\].
    pub range: (f64, f64),
    /// Per quantity column (12, file order without y): tread region and whole range.
    pub tread: [Deviation; 12],
    pub whole: [Deviation; 12],
    /// Jumps of the contact point on the wheel (Rwy changes by more than 1 mm between
    /// rows), as (y before, y after) \[m\], for A and for B.
    pub jumps: (Jumps, Jumps),
}

fn values(r: &TableRow) -> [f64; 12] {
    [
        r.n0, r.delta, r.a0, r.b0, r.rwy, r.r, r.c11, r.c22, r.c23, r.rrz, r.qpen0, r.rry,
    ]
}

/// Running max and sum of squares of |A − B| per column over one region.
#[derive(Default)]
struct Region {
    max: [Deviation; 12],
    sum_sq: [f64; 12],
    count: usize,
}

impl Region {
    fn add(&mut self, a: &[f64; 12], b: &[f64; 12], y: f64) {
        self.count += 1;
        for k in 0..12 {
            let d = (a[k] - b[k]).abs();
            self.sum_sq[k] += d * d;
            if d > self.max[k].max {
                self.max[k] = Deviation {
                    max: d,
                    rms: 0.0,
                    at: y,
                };
            }
        }
    }

    fn finish(mut self) -> [Deviation; 12] {
        for k in 0..12 {
            self.max[k].rms = (self.sum_sq[k] / self.count.max(1) as f64).sqrt();
        }
        self.max
    }
}

/// Contact jumps of a table: rows between which Rwy moves by more than 1 mm.
pub fn jumps(t: &ContactTable) -> Jumps {
    let mut out = Vec::new();
    for i in 1..t.len() {
        if let (Some(a), Some(b)) = (t.row(i - 1), t.row(i)) {
            if (b.rwy - a.rwy).abs() > 1e-3 {
                out.push((t.grid_y(i - 1), t.grid_y(i)));
            }
        }
    }
    out
}

/// Compares `a` and `b` on `a`'s grid points inside the common range (`b` interpolated).
/// B's values at y: its own row where y is one of its grid points (interpolating there
/// would add rounding of order 1e-13 to an exact match), interpolated between rows
/// otherwise.
fn row_at(b: &ContactTable, y: f64) -> Result<crate::table::TableRow, crate::table::OutOfTable> {
    let j = ((y - b.y_min()) / b.step()).round();
    if j >= 0.0 && (b.grid_y(j as usize) - y).abs() <= 1e-9 * b.step() {
        if let Some(row) = b.row(j as usize) {
            return Ok(row);
        }
    }
    b.interpolate(y.clamp(b.y_min(), b.y_max()))
}

pub fn compare(a: &ContactTable, b: &ContactTable) -> Result<Comparison, String> {
    let lo = a.y_min().max(b.y_min());
    let hi = a.y_max().min(b.y_max());
    if !(hi > lo) {
        return Err("the tables have no common range".into());
    }
    let mut tread = Region::default();
    let mut whole = Region::default();
    for i in 0..a.len() {
        let y = a.grid_y(i);
        if y < lo - 1e-12 || y > hi + 1e-12 {
            continue;
        }
        let (Some(ra), Ok(rb)) = (a.row(i), row_at(b, y)) else {
            continue;
        };
        let (va, vb) = (values(&ra), values(&rb));
        whole.add(&va, &vb, y);
        if y.abs() <= TREAD + 1e-12 {
            tread.add(&va, &vb, y);
        }
    }
    let (tread, whole) = (tread.finish(), whole.finish());
    Ok(Comparison {
        names: (a.source_name().to_string(), b.source_name().to_string()),
        range: (lo, hi),
        tread,
        whole,
        jumps: (jumps(a), jumps(b)),
    })
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "A: {}", self.names.0)?;
        writeln!(f, "B: {}", self.names.1)?;
        writeln!(
            f,
            "common range y = {:.2} ... {:.2} mm; tread region |y| <= {} mm",
            self.range.0 * 1e3,
            self.range.1 * 1e3,
            TREAD * 1e3
        )?;
        writeln!(
            f,
            "{:<7} {:>12} {:>12} {:>12} {:>12} {:>10}",
            "column", "tread max", "tread rms", "whole max", "whole rms", "at y [mm]"
        )?;
        for k in 0..12 {
            writeln!(
                f,
                "{:<7} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>10.2}",
                COLUMN_NAMES[k + 1],
                self.tread[k].max,
                self.tread[k].rms,
                self.whole[k].max,
                self.whole[k].rms,
                self.whole[k].at * 1e3
            )?;
        }
        for (label, list) in [("A", &self.jumps.0), ("B", &self.jumps.1)] {
            if list.is_empty() {
                writeln!(f, "contact jumps in {label}: none")?;
            }
            for (y0, y1) in list {
                writeln!(
                    f,
                    "contact jump in {label}: between y = {:.2} and {:.2} mm",
                    y0 * 1e3,
                    y1 * 1e3
                )?;
            }
        }
        Ok(())
    }
}
