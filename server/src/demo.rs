//! `exofit serve --demo`: an empty database gets two example patients, so a newcomer sees real
//! data at once: `DEMO-001` with the Winter (2009) recording kept in `tests/fixtures/` (one
//! stride of the right leg, a body mass so that its fit has dynamics) and its fit (the right
//! leg, the default profile), and `DEMO-002` (no body mass: its fit says the dynamics need one)
//! with a Vicon Nexus Plug-in Gait trial (both legs, several strides, foot-off events) and a fit
//! of both legs.
//! The data goes in through the API itself (requests to the router, in process), so it is
//! validated and analysed exactly as a clinic's would be. A database that already has
//! patients is left alone.
//!
//! The requests carry a clinician's API token of the first clinic, made for them and revoked
//! once they are done (the service's gate wants credentials like any client's).
//! [`demo_clinician`] adds the user `demo` (a clinician) with a random password.

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use serde_json::{Value, json};
use tower::ServiceExt;

use crate::access::Role;
use crate::store::{ClinicId, Store};

/// Winter, D. A. (2009), Biomechanics and Motor Control of Human Movement, Table A.1: a
/// healthy adult's right leg (see tests/fixtures/recordings/winter2009/).
const WINTER_CSV: &[u8] =
    include_bytes!("../../tests/fixtures/recordings/winter2009/sagittal_angles.csv");
const WINTER_QUERY: &str = "filename=sagittal_angles.csv\
    &map=hip_flex_filt6Hz_deg%3Dhip_flexion_right&map=knee_flex_filt6Hz_deg%3Dknee_flexion_right";

/// A Vicon Nexus Plug-in Gait walking trial (BTK's test data, BSD-style licence: see
/// tests/fixtures/recordings/real/c3d/README.md): two left and three right strides with the
/// file's foot-strike and foot-off events.
const VICON_C3D: &[u8] =
    include_bytes!("../../tests/fixtures/recordings/real/c3d/vicon_nexus_flat_events.c3d");

/// The clinic the demo data goes to: the first one (migration 0001's default clinic).
async fn demo_clinic(store: &Store) -> Result<ClinicId, String> {
    let clinics = store.clinics().await.map_err(|e| e.to_string())?;
    clinics
        .into_iter()
        .next()
        .map(|c| ClinicId(c.id))
        .ok_or_else(|| "the database has no clinic for the demo data".to_string())
}

/// Fills an empty database; returns whether it did.
pub async fn fill_if_empty(router: &Router, store: &Store) -> Result<bool, String> {
    let clinic = demo_clinic(store).await?;
    let token = store
        .create_token(
            &clinic,
            "demo data (revoked once added)",
            Role::Clinician,
            Some(1),
        )
        .await
        .map_err(|e| e.to_string())?;
    let filled = fill(router, &token.secret).await;
    store
        .revoke_token(Some(&clinic), &token.id)
        .await
        .map_err(|e| e.to_string())?;
    filled
}

/// The user `demo`, a clinician of the first clinic, with a new random password, which is
/// returned; `None` if `demo` exists already (its password is left alone).
pub async fn demo_clinician(store: &Store) -> Result<Option<String>, String> {
    if store
        .credentials("demo")
        .await
        .map_err(|e| e.to_string())?
        .is_some()
    {
        return Ok(None);
    }
    let clinic = demo_clinic(store).await?;
    let password = crate::accounts::secret::new_secret();
    let hash = {
        let password = password.clone();
        tokio::task::spawn_blocking(move || crate::accounts::password::hash(&password))
            .await
            .map_err(|e| e.to_string())?
    };
    store
        .create_user(&clinic, "demo", Role::Clinician, &hash)
        .await
        .map_err(|e| e.to_string())?;
    Ok(Some(password))
}

async fn fill(router: &Router, token: &str) -> Result<bool, String> {
    let patients = call(router, token, "GET", "/api/v1/patients?limit=1", None).await?;
    if patients["items"]
        .as_array()
        .is_some_and(|items| !items.is_empty())
    {
        return Ok(false);
    }
    // DEMO-001: the right leg (the one recorded) with the built-in profile; the thigh and
    // shank come from the patient.
    add_example(
        router,
        token,
        Example {
            patient: json!({
                "identifier": "DEMO-001",
                "display_name": "Example patient (Winter 2009, healthy adult)",
                "sex": "unknown",
                "thigh_mm": 314,
                "shank_mm": 417,
                "mass_kg": 56.7,
                "notes": "Demo data: the thigh and shank are Table A.1's marker distances; a body \
                          mass of 56.7 kg is given so that the fit carries its dynamics."
            }),
            session: json!({
                "date": "2009-01-01",
                "clinician": "Demo",
                "notes": "The recording is Winter (2009), Table A.1: one stride of the right leg."
            }),
            upload_query: WINTER_QUERY,
            file: WINTER_CSV,
            fit: json!({"side": "right", "profile_id": "default"}),
        },
    )
    .await?;
    // DEMO-002: the Vicon trial, both legs fitted.
    add_example(
        router,
        token,
        Example {
            patient: json!({
                "identifier": "DEMO-002",
                "display_name": "Example patient (Vicon Plug-in Gait trial, both legs)",
                "sex": "unknown",
                "height_m": 1.75,
                "notes": "Demo data: the file states no body measurements; the height is assumed \
                          and the thigh and shank are estimated from it. No body mass is given, so \
                          the fit says its dynamics need one."
            }),
            session: json!({
                "date": "2015-05-27",
                "clinician": "Demo",
                "notes": "BTK's Plug-in Gait sample PiG_Motion-FlatFoot-Full, cut to the angles."
            }),
            upload_query: "filename=vicon_nexus_flat_events.c3d",
            file: VICON_C3D,
            fit: json!({"side": "both", "profile_id": "default"}),
        },
    )
    .await?;
    Ok(true)
}

/// One example patient: its fields, a session, a recording's bytes with the upload's query,
/// and the fit to make of it.
struct Example {
    patient: Value,
    session: Value,
    upload_query: &'static str,
    file: &'static [u8],
    fit: Value,
}

/// Adds the patient, its session, the recording and the fit, each through the API.
async fn add_example(router: &Router, token: &str, example: Example) -> Result<(), String> {
    let patient = call(
        router,
        token,
        "POST",
        "/api/v1/patients",
        Some(json_body(&example.patient)),
    )
    .await?;
    let sessions = format!("/api/v1/patients/{}/sessions", id(&patient)?);
    let session = call(
        router,
        token,
        "POST",
        &sessions,
        Some(json_body(&example.session)),
    )
    .await?;
    let upload = format!(
        "/api/v1/sessions/{}/recordings?{}",
        id(&session)?,
        example.upload_query
    );
    let bytes = ("application/octet-stream", Body::from(example.file));
    let recording = call(router, token, "POST", &upload, Some(bytes)).await?;
    let fits = format!("/api/v1/recordings/{}/fits", id(&recording)?);
    call(router, token, "POST", &fits, Some(json_body(&example.fit))).await?;
    Ok(())
}

fn json_body(value: &Value) -> (&'static str, Body) {
    ("application/json", Body::from(value.to_string()))
}

fn id(resource: &Value) -> Result<&str, String> {
    resource["id"]
        .as_str()
        .ok_or_else(|| format!("the demo data has no id: {resource}"))
}

/// One request to the router; a JSON answer, or what went wrong.
async fn call(
    router: &Router,
    token: &str,
    method: &str,
    uri: &str,
    body: Option<(&'static str, Body)>,
) -> Result<Value, String> {
    let mut request = Request::builder()
        .method(method)
        .uri(uri)
        .header(header::AUTHORIZATION, format!("Bearer {token}"));
    let body = match body {
        Some((content_type, body)) => {
            request = request.header(header::CONTENT_TYPE, content_type);
            body
        }
        None => Body::empty(),
    };
    let request = request.body(body).map_err(|e| e.to_string())?;
    let response = router
        .clone()
        .oneshot(request)
        .await
        .map_err(|e| e.to_string())?;
    let status = response.status();
    let bytes = axum::body::to_bytes(response.into_body(), usize::MAX)
        .await
        .map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&bytes);
    if status != StatusCode::OK && status != StatusCode::CREATED {
        return Err(format!(
            "cannot add the demo data: {method} {uri}: {status}: {text}"
        ));
    }
    serde_json::from_str(&text).map_err(|e| format!("{method} {uri}: {e}"))
}
