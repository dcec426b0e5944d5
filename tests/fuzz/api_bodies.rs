//! Every JSON body of the API, fuzzed through the real router in process (requests handed to
//! it with `oneshot`, no socket, as `demo.rs` does): the create and patch bodies of patients,
//! sessions and profiles, a fit's body, and `simulate`'s. Bodies are arbitrary JSON, objects of
//! the real field names with any values, valid bodies with a few things changed, and damaged
//! or non-JSON bytes. Whatever the body:
//! - never a 5xx;
//! - every error answer is `application/problem+json` with `type`, `title`, `status` (the
//!   answer's) and `detail`;
//! - a 2xx answer reads back with GET exactly as answered, and each number the body gave
//!   reads back as given;
//! - no non-finite number is in the database (every REAL cell is checked after each case).
//!
//! Every request carries an admin API token of the default clinic, made through the store
//! before the router starts ([`TOKEN`]).

use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};
use std::time::Duration;

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use exofit::access::Role;
use exofit::http::{AppConfig, app};
use exofit::store::{ClinicId, Store};
use proptest::prelude::*;
use serde_json::{Value, json};
use sqlx::Row;
use sqlx::sqlite::{SqliteConnectOptions, SqlitePool};
use tower::ServiceExt;

use super::json;

const WINTER_CSV: &[u8] =
    include_bytes!("../../tests/fixtures/recordings/winter2009/sagittal_angles.csv");
const WINTER_QUERY: &str = "filename=sagittal_angles.csv\
    &map=hip_flex_filt6Hz_deg%3Dhip_flexion_right&map=knee_flex_filt6Hz_deg%3Dknee_flexion_right";

/// A fit's time limit in the fuzzed bodies that give none: a fuzzed inline profile may make a
/// wide search, which the default 30 s would let run; the limit is what bounds it either way.
const FUZZ_FIT_TIME_LIMIT_S: f64 = 1.0;

/// Every field name of every body (and their nested objects').
const NAMES: &[&str] = json::with_profile_and_dimensions![
    "identifier",
    "display_name",
    "birth_year",
    "sex",
    "height_m",
    "mass_kg",
    "thigh_mm",
    "shank_mm",
    "notes",
    "date",
    "clinician",
    "side",
    "profile_id",
    "profile",
    "hip_weight",
    "knee_weight",
    "min_transmission_deg",
    "min_margin_mm",
    "seed",
    "time_limit_s",
    "geometry",
    "samples",
    "crank_speed",
];

/// One fuzzed request's target.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    CreatePatient,
    PatchPatient,
    CreateSession,
    PatchSession,
    CreateProfile,
    PatchProfile,
    CreateFit,
    Simulate,
}

const TARGETS: [Target; 8] = [
    Target::CreatePatient,
    Target::PatchPatient,
    Target::CreateSession,
    Target::PatchSession,
    Target::CreateProfile,
    Target::PatchProfile,
    Target::CreateFit,
    Target::Simulate,
];

impl Target {
    fn request(self, ids: &Ids) -> (&'static str, String, &'static str) {
        let post = |path: String| ("POST", path, "application/json");
        let patch = |path: String| ("PATCH", path, "application/merge-patch+json");
        match self {
            Target::CreatePatient => post("/api/v1/patients".into()),
            Target::PatchPatient => patch(format!("/api/v1/patients/{}", ids.patient)),
            Target::CreateSession => post(format!("/api/v1/patients/{}/sessions", ids.patient)),
            Target::PatchSession => patch(format!("/api/v1/sessions/{}", ids.session)),
            Target::CreateProfile => post("/api/v1/profiles".into()),
            Target::PatchProfile => patch(format!("/api/v1/profiles/{}", ids.profile)),
            Target::CreateFit => post(format!("/api/v1/recordings/{}/fits", ids.recording)),
            Target::Simulate => post("/api/v1/simulate".into()),
        }
    }

    /// Valid bodies to start the mutations from.
    fn valid(self) -> Vec<Value> {
        let patient = json!({"identifier": "P-1", "display_name": "Example", "birth_year": 2012,
            "sex": "female", "height_m": 1.52, "mass_kg": 41.0, "thigh_mm": 370.0,
            "shank_mm": 360.0, "notes": "first visit\nwalks well"});
        let session = json!({"date": "2026-03-14", "clinician": "Dr. Example", "height_m": 1.52,
            "mass_kg": 41.0, "thigh_mm": 370.0, "shank_mm": 360.0, "notes": "second"});
        let profile = json!({"name": "Small frame", "base": {"FG": 80.0, "HI": 120.0},
            "adjustable": [{"dimension": "FG", "min_mm": 60.0, "max_mm": 120.0, "step_mm": 1.0}]});
        match self {
            Target::CreatePatient => vec![patient, json!({"identifier": "P-2"})],
            Target::PatchPatient => vec![patient, json!({"height_m": 1.55, "notes": null})],
            Target::CreateSession => vec![session, json!({"date": "2009-01-01"})],
            Target::PatchSession => vec![session, json!({"clinician": "Dr. Other", "notes": null})],
            Target::CreateProfile => vec![profile, json!({"name": "Plain"})],
            Target::PatchProfile => vec![profile, json!({"base": {"FG": 85.0, "HI": null}})],
            Target::CreateFit => vec![
                json!({"side": "right", "profile_id": "default", "seed": 3}),
                json!({"side": "auto", "thigh_mm": 314.0, "shank_mm": 417.0, "hip_weight": 0.5,
                    "knee_weight": 2.0, "min_transmission_deg": 20.0, "min_margin_mm": 1.0,
                    "profile": {"name": "inline", "base": {"FG": 100.0}}}),
            ],
            Target::Simulate => vec![
                json!({"geometry": {"FG": 100.0}, "samples": 72, "side": "left"}),
                json!({"crank_speed": 3.5, "side": "right", "samples": 2}),
            ],
        }
    }
}

/// The ids of the resources the patches and the fits act on.
#[derive(Debug)]
struct Ids {
    patient: String,
    session: String,
    recording: String,
    profile: String,
}

/// One service over one database for the whole binary, and a second connection to read its
/// cells directly.
struct Fixture {
    runtime: tokio::runtime::Runtime,
    router: Router,
    ids: Ids,
    db: SqlitePool,
    /// Each table and its columns.
    tables: Vec<(String, Vec<String>)>,
    /// Held for a whole case: the properties run in parallel and patch the same resources, so
    /// without it another case's PATCH could land between a PATCH and its read-back.
    one_case_at_a_time: Mutex<()>,
}

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        let (router, ids, db, tables) = runtime.block_on(async {
            let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
                .join(format!("fuzz-{}.db", std::process::id()));
            for suffix in ["", "-wal", "-shm"] {
                let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
            }
            let store = Store::open(&path).await.expect("the store opens");
            let token = store
                .create_token(&ClinicId::default_clinic(), "fuzz", Role::Admin, None)
                .await
                .expect("the fuzz token is made");
            TOKEN.set(token.secret).expect("one fixture");
            let config = AppConfig {
                web_dir: super::repository().join("web"),
                request_timeout: Duration::from_secs(60),
                ..AppConfig::default()
            };
            let router = app(store, &config);
            let ids = setup(&router).await;
            let db = SqlitePool::connect_with(SqliteConnectOptions::new().filename(&path))
                .await
                .unwrap();
            let mut tables = Vec::new();
            let names = sqlx::query(
                "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' \
                 AND name NOT LIKE '_sqlx%'",
            )
            .fetch_all(&db)
            .await
            .unwrap();
            for row in names {
                let table: String = row.get(0);
                let columns = sqlx::query("SELECT name FROM pragma_table_info(?)")
                    .bind(&table)
                    .fetch_all(&db)
                    .await
                    .unwrap()
                    .iter()
                    .map(|r| r.get::<String, _>(0))
                    .collect();
                tables.push((table, columns));
            }
            (router, ids, db, tables)
        });
        Fixture {
            runtime,
            router,
            ids,
            db,
            tables,
            one_case_at_a_time: Mutex::new(()),
        }
    })
}

/// The admin token every request sends (set before the first request).
static TOKEN: OnceLock<String> = OnceLock::new();

/// A patient, a session, the Winter recording and a profile, made through the API.
async fn setup(router: &Router) -> Ids {
    let created = |answer: Answer| {
        assert_eq!(answer.status, StatusCode::CREATED, "{}", answer.text());
        answer.json()["id"].as_str().unwrap().to_string()
    };
    let patient = created(
        send(
            router,
            "POST",
            "/api/v1/patients",
            "application/json",
            json!({"identifier": "FUZZ-BASE", "thigh_mm": 314, "shank_mm": 417})
                .to_string()
                .into_bytes(),
        )
        .await,
    );
    let session = created(
        send(
            router,
            "POST",
            &format!("/api/v1/patients/{patient}/sessions"),
            "application/json",
            json!({"date": "2009-01-01"}).to_string().into_bytes(),
        )
        .await,
    );
    let recording = created(
        send(
            router,
            "POST",
            &format!("/api/v1/sessions/{session}/recordings?{WINTER_QUERY}"),
            "application/octet-stream",
            WINTER_CSV.to_vec(),
        )
        .await,
    );
    let profile = created(
        send(
            router,
            "POST",
            "/api/v1/profiles",
            "application/json",
            json!({"name": "fuzz base"}).to_string().into_bytes(),
        )
        .await,
    );
    Ids {
        patient,
        session,
        recording,
        profile,
    }
}

struct Answer {
    status: StatusCode,
    content_type: String,
    location: Option<String>,
    body: Vec<u8>,
}

impl Answer {
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or(Value::Null)
    }
}

async fn send(
    router: &Router,
    method: &str,
    uri: &str,
    content_type: &str,
    body: Vec<u8>,
) -> Answer {
    let request = Request::builder()
        .method(method)
        .uri(uri)
        .header(header::CONTENT_TYPE, content_type)
        .header(
            header::AUTHORIZATION,
            format!(
                "Bearer {}",
                TOKEN.get().expect("the fixture made the token")
            ),
        )
        .body(Body::from(body))
        .unwrap();
    let response = router.clone().oneshot(request).await.unwrap();
    let status = response.status();
    let text_header = |name| {
        response
            .headers()
            .get(name)
            .and_then(|v| v.to_str().ok())
            .map(str::to_string)
    };
    let content_type = text_header(header::CONTENT_TYPE).unwrap_or_default();
    let location = text_header(header::LOCATION);
    let body = axum::body::to_bytes(response.into_body(), usize::MAX)
        .await
        .unwrap()
        .to_vec();
    Answer {
        status,
        content_type,
        location,
        body,
    }
}

/// Sends `body` to `target` and checks the answer, the read-back and the database.
fn run(target: Target, body: Vec<u8>) -> Result<(StatusCode, String), TestCaseError> {
    let fixture = fixture();
    let _alone = fixture
        .one_case_at_a_time
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    fixture.runtime.block_on(async {
        let (method, uri, content_type) = target.request(&fixture.ids);
        let given: Value = serde_json::from_slice(&body).unwrap_or(Value::Null);
        let answer = send(&fixture.router, method, &uri, content_type, body).await;
        check_answer(&answer)?;
        if answer.status.is_success() {
            let answered = answer.json();
            let read_at = match target {
                Target::Simulate => None,
                Target::PatchPatient | Target::PatchSession | Target::PatchProfile => Some(uri),
                _ => Some(
                    answer
                        .location
                        .clone()
                        .expect("a created resource has a Location"),
                ),
            };
            if let Some(read_at) = read_at {
                let read = send(
                    &fixture.router,
                    "GET",
                    &read_at,
                    "application/json",
                    Vec::new(),
                )
                .await;
                prop_assert_eq!(read.status, StatusCode::OK, "{}", read.text());
                prop_assert_eq!(
                    &read.json(),
                    &answered,
                    "GET {} differs from the answer",
                    read_at
                );
            }
            check_given_numbers(target, &given, &answered)?;
        }
        check_database(fixture).await?;
        Ok((answer.status, answer.text()))
    })
}

fn check_answer(answer: &Answer) -> Result<(), TestCaseError> {
    prop_assert!(
        !answer.status.is_server_error(),
        "{}: {}",
        answer.status,
        answer.text()
    );
    if answer.status.is_client_error() {
        prop_assert_eq!(
            &answer.content_type,
            "application/problem+json",
            "{}",
            answer.text()
        );
        let problem = answer.json();
        for member in ["type", "title", "detail"] {
            prop_assert!(problem[member].is_string(), "no {member}: {problem}");
        }
        prop_assert_eq!(
            problem["status"].as_u64(),
            Some(u64::from(answer.status.as_u16()))
        );
    } else {
        prop_assert!(
            answer.status.is_success(),
            "{}: {}",
            answer.status,
            answer.text()
        );
        prop_assert!(answer.json().is_object(), "{}", answer.text());
    }
    Ok(())
}

/// Each number the body gave at the top level (and in a profile's `base`) reads back as given.
fn check_given_numbers(
    target: Target,
    given: &Value,
    answered: &Value,
) -> Result<(), TestCaseError> {
    let pairs: Vec<(&Value, &Value)> = match target {
        Target::CreatePatient
        | Target::PatchPatient
        | Target::CreateSession
        | Target::PatchSession => {
            vec![(given, answered)]
        }
        Target::CreateProfile | Target::PatchProfile => {
            match (json::field(given, "base"), json::field(answered, "base")) {
                (Some(g), Some(a)) => vec![(g, a)],
                _ => vec![],
            }
        }
        // A fit's body is stored as given; the answer's numbers are checked for finiteness.
        Target::CreateFit => vec![(given, &answered["request"]["given"])],
        Target::Simulate => vec![],
    };
    for (given, answered) in pairs {
        let Some(map) = given.as_object() else {
            continue;
        };
        for (name, value) in map {
            if let Some(x) = value.as_f64() {
                let back = answered.get(name).and_then(Value::as_f64);
                prop_assert_eq!(
                    back,
                    Some(x),
                    "{} was given as {} and reads back as {:?}",
                    name,
                    value,
                    answered.get(name)
                );
            }
        }
    }
    let mut numbers = Vec::new();
    json::numbers(answered, &mut numbers);
    prop_assert!(numbers.iter().all(|x| x.is_finite()));
    Ok(())
}

/// No REAL cell of any table holds an infinity (SQLite keeps no NaN: it stores NULL instead,
/// which the read-back checks catch).
async fn check_database(fixture: &Fixture) -> Result<(), TestCaseError> {
    for (table, columns) in &fixture.tables {
        let condition = columns
            .iter()
            .map(|c| {
                format!("(typeof(\"{c}\") = 'real' AND abs(\"{c}\") > 1.7976931348623157e308)")
            })
            .collect::<Vec<_>>()
            .join(" OR ");
        // The names come from sqlite_master, not from a request.
        let sql = format!("SELECT count(*) FROM \"{table}\" WHERE {condition}");
        let bad: i64 = sqlx::query(sqlx::AssertSqlSafe(sql))
            .fetch_one(&fixture.db)
            .await
            .unwrap()
            .get(0);
        prop_assert_eq!(bad, 0, "{} has an infinite number", table);
    }
    Ok(())
}

/// A body for a target: JSON text of `value`, with a fit's time limit bounded (see
/// [`FUZZ_FIT_TIME_LIMIT_S`]).
fn body_of(target: Target, mut value: Value) -> Vec<u8> {
    if target == Target::CreateFit
        && let Value::Object(map) = &mut value
    {
        map.entry("time_limit_s")
            .or_insert(json!(FUZZ_FIT_TIME_LIMIT_S));
    }
    value.to_string().into_bytes()
}

fn target() -> impl Strategy<Value = Target> {
    prop::sample::select(TARGETS.to_vec())
}

fn all_valid() -> Vec<Value> {
    TARGETS.iter().flat_map(|t| t.valid()).collect()
}

proptest! {
    #![proptest_config(super::config(1000))]

    #[test]
    fn arbitrary_json_is_answered_cleanly(target in target(), value in json::value(NAMES)) {
        run(target, body_of(target, value))?;
    }

    #[test]
    fn objects_of_the_real_fields_are_answered_cleanly(target in target(), value in json::object_of(NAMES)) {
        run(target, body_of(target, value))?;
    }

    #[test]
    fn valid_bodies_with_changes_are_answered_cleanly(
        (target, base) in target().prop_flat_map(|t| (Just(t), prop::sample::select(t.valid()))),
        changes in prop::collection::vec(json::change(NAMES), 1..5),
    ) {
        run(target, body_of(target, json::apply(&base, &changes)))?;
    }

    #[test]
    fn damaged_bodies_are_answered_cleanly(target in target(), bytes in json::raw_body(all_valid())) {
        run(target, bytes)?;
    }
}

#[test]
fn every_valid_body_is_accepted() {
    for target in TARGETS {
        for (k, valid) in target.valid().into_iter().enumerate() {
            // Identifiers and names are unique: each valid creation gets its own.
            let mut valid = valid;
            for field in ["identifier", "name"] {
                if let Some(Value::String(s)) = valid.get_mut(field) {
                    s.push_str(&format!(" valid {k} {}", unique()));
                }
            }
            let (status, text) = run(target, body_of(target, valid.clone()))
                .unwrap_or_else(|e| panic!("{target:?} {valid}: {e}"));
            assert!(status.is_success(), "{target:?} {valid}: {status} {text}");
        }
    }
}

/// A name no other case uses.
fn unique() -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed).to_string()
}
