//! `GET /api/v1/fits/{fit_id}/curves.csv` and `/curves.mot`: a stored fit's target (the
//! recorded mean cycle) and predicted (what the device imposes) hip and knee flexion, one
//! row per percent of the gait cycle (0..100, 101 rows), four columns per fitted leg, in
//! degrees. Each leg's percent is of its own cycle, from its own heel strike, as in the
//! fit's result.
//!
//! - [`csv`]: a header row `percent_gait_cycle,hip_flexion_right_recorded_deg,...`, then the
//!   numbers exactly as the stored result has them (shortest text that reads back as the same
//!   number).
//! - [`mot`]: an OpenSim motion file that OpenSim's own readers (`Storage`,
//!   `TimeSeriesTable`) accept: the header (`name`, `version=1`, `nRows`, `nColumns`,
//!   `inDegrees=yes`, `endheader`), then tab-separated columns whose first is `time`, the
//!   time within the cycle in seconds (percent times the fit's cycle time), and
//!   `percent_gait_cycle` among the others. `tests/contract/check_mot.py` checks it with
//!   OpenSim.

use axum::extract::{Path, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use kinematics::fit::{RecordingFit, SideFit};
use kinematics::mechanism::CYCLE_POINTS;

use crate::http::AppState;
use crate::http::extract::clinic::Clinic;
use crate::http::extract::role::Viewer;
use crate::http::openapi::{Gone, NotFound};
use crate::http::problem::Problem;
use crate::http::respond::{etag, found};

/// The curves' columns and rows, without the time: shared by both writers.
struct Table {
    /// `percent_gait_cycle` first.
    labels: Vec<String>,
    /// `CYCLE_POINTS` rows, each `labels.len()` numbers.
    rows: Vec<Vec<f64>>,
}

/// `None` when a curve is not 101 points (a fit's always are: never written with a gap).
fn table(fit: &RecordingFit) -> Option<Table> {
    let mut labels = vec!["percent_gait_cycle".to_string()];
    let mut columns: Vec<&[f64]> = Vec::new();
    for leg in &fit.fit.legs {
        for (label, values) in leg_columns(leg) {
            labels.push(label);
            columns.push(values);
        }
    }
    if columns.iter().any(|c| c.len() != CYCLE_POINTS) {
        return None;
    }
    let rows = (0..CYCLE_POINTS)
        .map(|j| {
            std::iter::once(j as f64)
                .chain(columns.iter().map(|c| c[j]))
                .collect()
        })
        .collect();
    Some(Table { labels, rows })
}

fn leg_columns(leg: &SideFit) -> [(String, &[f64]); 4] {
    let side = leg.side;
    [
        (
            format!("hip_flexion_{side}_recorded_deg"),
            &leg.target_cycle.hip_flexion_deg,
        ),
        (
            format!("hip_flexion_{side}_device_deg"),
            &leg.predicted_cycle.hip_flexion_deg,
        ),
        (
            format!("knee_flexion_{side}_recorded_deg"),
            &leg.target_cycle.knee_flexion_deg,
        ),
        (
            format!("knee_flexion_{side}_device_deg"),
            &leg.predicted_cycle.knee_flexion_deg,
        ),
    ]
}

/// The curves as CSV (comma-separated, a header row, `\n` line ends).
pub fn csv(fit: &RecordingFit) -> Option<String> {
    let t = table(fit)?;
    let mut out = t.labels.join(",");
    out.push('\n');
    for row in &t.rows {
        let cells: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    Some(out)
}

/// The curves as an OpenSim `.mot` named `name`, `time` in seconds within the cycle.
pub fn mot(fit: &RecordingFit, name: &str) -> Option<String> {
    let t = table(fit)?;
    let cycle_s = fit.fit.cycle_time_s;
    let mut out = format!(
        "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=yes\nendheader\ntime\t{}\n",
        t.rows.len(),
        t.labels.len() + 1,
        t.labels.join("\t")
    );
    for row in &t.rows {
        let time = row[0] / 100.0 * cycle_s;
        let cells: Vec<String> = std::iter::once(time)
            .chain(row.iter().copied())
            .map(|v| v.to_string())
            .collect();
        out.push_str(&cells.join("\t"));
        out.push('\n');
    }
    Some(out)
}

const FIT_ID: &str = "The fit's id (opaque)";

/// The fit's target and predicted curves as CSV.
#[utoipa::path(get, operation_id = "get_fit_curves_csv", path = "/fits/{fit_id}/curves.csv", tag = "fits",
    params(("fit_id" = String, Path, description = FIT_ID)),
    responses(
        (status = 200, description = "A header row `percent_gait_cycle,hip_flexion_SIDE_recorded_deg,...`, \
            then 101 rows (0 to 100 % of the gait cycle), four columns per fitted leg, degrees",
            content((String = "text/csv")),
            headers(
                ("Content-Disposition" = String, description = "attachment; filename=\"fit-ID-curves.csv\""),
                ("ETag" = String, description = "The fit's version"))),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
    ))]
pub async fn curves_csv(
    _role: Viewer,
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let (fit, version) = stored(&state, &clinic, &id).await?;
    answer(
        "text/csv; charset=utf-8",
        &format!("fit-{id}-curves.csv"),
        version,
        csv(&fit).ok_or_else(not_101)?,
    )
}

/// The fit's target and predicted curves as an OpenSim motion file (`.mot`).
#[utoipa::path(get, operation_id = "get_fit_curves_mot", path = "/fits/{fit_id}/curves.mot", tag = "fits",
    params(("fit_id" = String, Path, description = FIT_ID)),
    responses(
        (status = 200, description = "OpenSim's motion format (`version=1`, `inDegrees=yes`, \
            `endheader`), tab-separated: `time` (seconds within the cycle), `percent_gait_cycle`, \
            then four columns per fitted leg; 101 rows",
            content((String = "text/plain")),
            headers(
                ("Content-Disposition" = String, description = "attachment; filename=\"fit-ID-curves.mot\""),
                ("ETag" = String, description = "The fit's version"))),
        (status = 404, response = NotFound),
        (status = 410, response = Gone),
    ))]
pub async fn curves_mot(
    _role: Viewer,
    State(state): State<AppState>,
    Clinic(clinic): Clinic,
    Path(id): Path<String>,
) -> Result<Response, Problem> {
    let (fit, version) = stored(&state, &clinic, &id).await?;
    answer(
        "text/plain; charset=utf-8",
        &format!("fit-{id}-curves.mot"),
        version,
        mot(
            &fit,
            &format!("exofit fit {id}: hip and knee flexion, recorded and device"),
        )
        .ok_or_else(not_101)?,
    )
}

fn not_101() -> Problem {
    Problem::internal("a stored fit has a curve that is not 101 points")
}

/// The stored fit's result, read back, and its version.
async fn stored(
    state: &AppState,
    clinic: &crate::store::ClinicId,
    id: &str,
) -> Result<(RecordingFit, i64), Problem> {
    let fit = found(state.store.fit(clinic, id).await?, "fit")?;
    let result = fit.result.parse().map_err(Problem::internal)?;
    Ok((result, fit.meta.version))
}

fn answer(
    content_type: &'static str,
    file_name: &str,
    version: i64,
    body: String,
) -> Result<Response, Problem> {
    // The id is a UUID (the lookup found it), so the name is plain ASCII.
    let disposition = HeaderValue::from_str(&format!("attachment; filename=\"{file_name}\""))
        .map_err(Problem::internal)?;
    Ok((
        [
            (header::CONTENT_TYPE, HeaderValue::from_static(content_type)),
            (header::CONTENT_DISPOSITION, disposition),
            (header::ETAG, etag(version)),
        ],
        body,
    )
        .into_response())
}
