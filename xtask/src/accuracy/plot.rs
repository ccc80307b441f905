//! Error against wall time, log–log, one marker shape and colour per
//! configuration family (joined across resolution levels), the Pareto
//! front as a dashed line (the shared [`crate::plot::log_log`]).

use std::path::Path;

use super::Row;
use super::problems::Problem;
use crate::plot::{LogLog, log_log};

/// Writes the plot of `rows` (one problem's) to `path`.
pub fn error_against_time(path: &Path, problem: &Problem, rows: &[&Row]) -> Result<(), String> {
    let finite: Vec<&Row> = rows
        .iter()
        .copied()
        .filter(|r| r.error.is_finite() && r.error > 0.0 && r.seconds > 0.0)
        .collect();
    if finite.is_empty() {
        return Err(format!("plot {}: no finite errors to plot", path.display()));
    }
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in &finite {
        let point = (r.seconds, r.error);
        match series.iter_mut().find(|(name, _)| *name == r.family) {
            Some((_, points)) => points.push(point),
            None => series.push((r.family.clone(), vec![point])),
        }
    }
    // The Pareto front: no run both faster and more accurate.
    let front = super::report::pareto(&finite)
        .into_iter()
        .map(|i| (finite[i].seconds, finite[i].error))
        .collect();
    log_log(
        path,
        &LogLog {
            title: format!("{}: error against wall time", problem.name),
            x: "wall time, s",
            y: "error",
            y_format: &|v| format!("{:.1} %", 100.0 * v),
            series,
            front: Some(("Pareto front".into(), front)),
        },
    )
}
