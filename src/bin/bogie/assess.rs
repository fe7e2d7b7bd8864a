//! `bogie assess`: a set of track cases run and judged by the running-safety figures,
//! printed as one table (and written as CSV, and plotted) against their limits.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;

use cooperrider_bogie::running_safety::{FigureKind, SafetyFigure};
use cooperrider_bogie::simulation::assessment::{self, CaseResult, Cases, Ending};
use cooperrider_bogie::support::figure::Rounded;

use super::failure::{Failed, Failure};
use super::output::{check_writable, draw_plot};
use super::progress::Bar;
use super::{load_table, BogieArgs};

#[derive(Args)]
pub(super) struct AssessArgs {
    #[command(flatten)]
    bogie: BogieArgs,
    /// The track cases (docs/track.md, "Assessing a set of track cases"): each a speed,
    /// a length and a track [default: docs/examples/assessment.json of the project].
    #[arg(long, value_name = "FILE.json")]
    cases: Option<PathBuf>,
    /// Threads to run cases on [default: all cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Also write the table, with whose each figure is and where, to FILE.csv.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// PNG plot of each case's figures over their limits (made from --out's CSV by
    /// scripts/plot-assessment in the project's venv).
    #[arg(long, value_name = "FILE.png", requires = "out")]
    plot: Option<PathBuf>,
}

/// The project's own example cases, found as the contact table is.
fn default_cases() -> Option<PathBuf> {
    [
        PathBuf::from("docs/examples/assessment.json"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/examples/assessment.json"),
    ]
    .into_iter()
    .find(|p| p.is_file())
}

pub(super) fn run(args: AssessArgs) -> Result<(), Failure> {
    let path = match &args.cases {
        Some(path) => path.clone(),
        None => default_cases().ok_or_else(|| {
            "no --cases given and the project's docs/examples/assessment.json was not found \
             (looked in the current directory and in the source tree)"
                .to_string()
        })?,
    };
    let cases = Cases::from_file(&path)?;
    for file in [&args.out, &args.plot].into_iter().flatten() {
        check_writable(file)?;
    }
    let table = load_table(&args.bogie.table)?;
    let setup = args.bogie.setup()?;
    assessment::check(&setup, &cases)?;
    let threads = match args.threads {
        Some(n) => n.into(),
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    eprintln!(
        "bogie: assessing {} case{} of {} on {threads} thread{}",
        cases.cases.len(),
        if cases.cases.len() == 1 { "" } else { "s" },
        path.display(),
        if threads == 1 { "" } else { "s" }
    );
    let bar = Bar::counting("assessing", "m");
    let results = assessment::assess(&table, &setup, &cases, threads, &bar);
    drop(bar);
    let results = results.failed()?;
    print!("{}", markdown(&results));
    if let Some(out) = &args.out {
        std::fs::write(out, csv(&results))
            .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
        eprintln!("bogie: wrote {}", out.display());
    }
    if let (Some(out), Some(plot)) = (&args.out, &args.plot) {
        let arguments = [
            out.clone().into_os_string(),
            plot.clone().into_os_string(),
            table.source_name().into(),
        ];
        draw_plot("plot-assessment", &arguments, plot)?;
    }
    let failed: Vec<String> = results
        .iter()
        .filter_map(|r| match &r.ending {
            Ending::Failed(message) => Some(format!("case \"{}\": {message}", r.name)),
            _ => None,
        })
        .collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(Failure::Failed(format!(
            "{} of {} cases did not run to their end, so their figures are incomplete: {}",
            failed.len(),
            results.len(),
            failed.join("; ")
        )))
    }
}

/// A figure as the table shows it: its value, ✗ when above its limit, or — when the run
/// did not cover its window.
fn cell(figure: &SafetyFigure, decimals: usize) -> String {
    match figure.shown() {
        None => "—".to_string(),
        Some(v) if figure.exceeds() == Some(true) => format!("{} ✗", Rounded(v, decimals)),
        Some(v) => Rounded(v, decimals).to_string(),
    }
}

/// The decimals shown of each figure.
fn decimals(kind: FigureKind) -> usize {
    match kind {
        FigureKind::QuotientMean | FigureKind::AngleOfAttack => 3,
        _ => 1,
    }
}

/// The table in Markdown: a row per case, each figure's limit in its heading.
fn markdown(results: &[CaseResult]) -> String {
    let mut text = String::from("| case | V [m/s] | run [m] |");
    if let Some(first) = results.first() {
        for figure in &first.figures {
            let unit = match figure.kind {
                FigureKind::QuotientMean => "",
                FigureKind::AngleOfAttack => " [mrad]",
                _ => " [kN]",
            };
            let limit = match figure.shown_limit() {
                Some(l) => format!(" ≤ {}", Rounded(l, decimals(figure.kind))),
                None => String::new(),
            };
            let _ = write!(text, " {}{unit}{limit} |", figure.kind.label());
        }
    }
    text.push_str(
        " car body rms ÿ / z̈ [m/s²] | car body peak ÿ / z̈ [m/s²] | verdict |\n|---|---|---|",
    );
    text.push_str(&"---|".repeat(FigureKind::ALL.len() + 3));
    text.push('\n');
    for r in results {
        let _ = write!(
            text,
            "| {} | {} | {} |",
            r.name,
            Rounded(r.speed, 1),
            Rounded(r.distance, 0)
        );
        for figure in &r.figures {
            let _ = write!(text, " {} |", cell(figure, decimals(figure.kind)));
        }
        let pair = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => format!("{} / {}", Rounded(a, 3), Rounded(b, 3)),
            _ => "—".to_string(),
        };
        let (rms, peak) = match &r.car_body {
            Some(c) => (
                pair(c.lateral_rms, c.vertical_rms),
                pair(c.lateral_peak, c.vertical_peak),
            ),
            None => ("—".to_string(), "—".to_string()),
        };
        let _ = writeln!(text, " {rms} | {peak} | {} |", r.verdict());
    }
    text
}

/// A CSV field, quoted when it holds a comma or a quote.
fn field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The table as CSV: per case and figure its value (in kN, mrad), whose it is, where
/// (s [m]) and its limit, then whether it exceeds it; a wagon's car-body accelerations
/// [m/s²] (empty for a bogie); the run's ending and verdict.
fn csv(results: &[CaseResult]) -> String {
    let mut text = String::from("case,V,length,distance,ending");
    for kind in FigureKind::ALL {
        let c = kind.column();
        let _ = write!(text, ",{c},{c}_whose,{c}_s,{c}_limit,{c}_exceeds");
    }
    text.push_str(",car_body_lateral_rms,car_body_lateral_peak,car_body_vertical_rms,car_body_vertical_peak,verdict\n");
    let number = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    for r in results {
        let ending = match r.ending {
            Ending::Completed => "completed",
            Ending::LeftTable { .. } => "left_table",
            Ending::Failed(_) => "failed",
        };
        let _ = write!(
            text,
            "{},{},{},{},{ending}",
            field(&r.name),
            r.speed,
            r.length,
            r.distance
        );
        for figure in &r.figures {
            let (whose, at) = match &figure.largest {
                Some((largest, whose)) => (whose.as_str(), Some(largest.at)),
                None => ("", None),
            };
            let exceeds = figure.exceeds().map_or("", |e| if e { "1" } else { "0" });
            let _ = write!(
                text,
                ",{},{whose},{},{},{exceeds}",
                number(figure.shown()),
                number(at),
                number(figure.shown_limit())
            );
        }
        let car_body = r.car_body.map_or([None; 4], |c| {
            [
                c.lateral_rms,
                c.lateral_peak,
                c.vertical_rms,
                c.vertical_peak,
            ]
        });
        for value in car_body {
            let _ = write!(text, ",{}", number(value));
        }
        let _ = writeln!(text, ",{}", field(&r.verdict()));
    }
    text
}
