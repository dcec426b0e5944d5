//! The audit trail: one row for every access under `/api/v1`, with its action, resource,
//! outcome and request id; changes and their rows committed together; the table refuses
//! UPDATE and DELETE; `GET /api/v1/audit` filters and pages, within the clinic.
//!
//! The tests' requests all act as one actor of the default clinic (`anonymous` until the
//! authentication layer is merged; the harness's token after): [`the_actor`] checks that
//! every row names the same one, and that it is a name the trail uses.

use exofit::store::{AuditAction, AuditFilter, Caller, ClinicId, Entry, Outcome, Store};
use reqwest::StatusCode;
use serde_json::{Value, json};

use crate::support::{TestApp, error_fields, fixture, location, problem, read, spawn_app};

const DEFAULT_CLINIC: &str = "00000000-0000-4000-8000-000000000001";
const WINTER_QUERY: &str = "filename=w.csv&map=hip_flex_filt6Hz_deg%3Dhip_flexion_right&map=knee_flex_filt6Hz_deg%3Dknee_flexion_right";

/// Sends `method path` with `x-request-id: id` (and a JSON body).
async fn send(
    app: &TestApp,
    method: reqwest::Method,
    path: &str,
    id: &str,
    body: Option<Value>,
) -> reqwest::Response {
    let mut request = app
        .client
        .request(method, app.url(path))
        .header("x-request-id", id);
    if let Some(body) = body {
        request = request
            .header("content-type", "application/json")
            .body(body.to_string());
    }
    request.send().await.unwrap()
}

/// Every row the clinic's trail shows for `query`, following every cursor.
async fn all_rows(app: &TestApp, query: &str) -> Vec<Value> {
    let mut rows = Vec::new();
    let mut cursor: Option<String> = None;
    loop {
        let mut path = format!("/api/v1/audit?{query}");
        if let Some(c) = &cursor {
            path.push_str(&format!("&cursor={c}"));
        }
        let page = app.get(&path).await;
        assert_eq!(page.status(), 200, "{path}");
        let page: Value = page.json().await.unwrap();
        rows.extend(page["items"].as_array().unwrap().iter().cloned());
        match page["next_cursor"].as_str() {
            Some(c) => cursor = Some(c.to_string()),
            None => return rows,
        }
    }
}

/// The one actor every row of `rows` names (`anonymous`, `user:ID` or `token:ID`).
fn the_actor(rows: &[Value]) -> String {
    let actor = rows[0]["actor"].as_str().unwrap().to_string();
    assert!(
        actor == "anonymous" || actor.starts_with("token:") || actor.starts_with("user:"),
        "{actor}"
    );
    for r in rows {
        assert_eq!(r["actor"], actor.as_str(), "{r}");
    }
    actor
}

/// (action, resource, outcome, status, request id) of each row.
fn summary(rows: &[Value]) -> Vec<(String, String, String, u16, String)> {
    rows.iter()
        .map(|r| {
            (
                r["action"].as_str().unwrap().to_string(),
                r["resource"].as_str().unwrap().to_string(),
                r["outcome"].as_str().unwrap().to_string(),
                r["status"].as_u64().unwrap() as u16,
                r["request_id"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect()
}

fn row(
    action: &str,
    resource: &str,
    outcome: &str,
    status: u16,
    id: &str,
) -> (String, String, String, u16, String) {
    (
        action.into(),
        resource.into(),
        outcome.into(),
        status,
        id.into(),
    )
}

#[tokio::test]
async fn every_access_writes_one_row_with_its_action_resource_outcome_and_request_id() {
    use reqwest::Method;
    let app = spawn_app().await;
    let created = send(
        &app,
        Method::POST,
        "/api/v1/patients",
        "r01",
        Some(json!({"identifier": "P1"})),
    )
    .await;
    assert_eq!(created.status(), 201);
    let patient = location(&created);
    let duplicate = send(
        &app,
        Method::POST,
        "/api/v1/patients",
        "r02",
        Some(json!({"identifier": "P1"})),
    )
    .await;
    assert_eq!(duplicate.status(), 409);
    assert_eq!(
        send(&app, Method::GET, &patient, "r03", None)
            .await
            .status(),
        200
    );
    let search = "/api/v1/patients?q=P&limit=5";
    assert_eq!(
        send(&app, Method::GET, search, "r04", None).await.status(),
        200
    );
    let patched = send(&app, Method::PATCH, &patient, "r05", None).await;
    assert_eq!(patched.status(), 415);
    let patched = app
        .client
        .patch(app.url(&patient))
        .header("x-request-id", "r06")
        .header("content-type", "application/merge-patch+json")
        .body(r#"{"notes": "seen"}"#)
        .send()
        .await
        .unwrap();
    assert_eq!(patched.status(), 200);
    let missing = "/api/v1/patients/00000000-0000-4000-8000-0000000000ff";
    assert_eq!(
        send(&app, Method::GET, missing, "r07", None).await.status(),
        404
    );
    let session = send(
        &app,
        Method::POST,
        &format!("{patient}/sessions"),
        "r08",
        Some(json!({"date": "2026-03-14", "thigh_mm": 314, "shank_mm": 417})),
    )
    .await;
    assert_eq!(session.status(), 201);
    let session = location(&session);
    let upload = app
        .client
        .post(app.url(&format!("{session}/recordings?{WINTER_QUERY}")))
        .header("x-request-id", "r09")
        .body(read(&fixture("winter2009/sagittal_angles.csv")))
        .send()
        .await
        .unwrap();
    assert_eq!(upload.status(), 201);
    let recording = location(&upload);
    assert_eq!(
        send(&app, Method::GET, &recording, "r10", None)
            .await
            .status(),
        200
    );
    let file = format!("{recording}/file");
    assert_eq!(
        send(&app, Method::GET, &file, "r11", None).await.status(),
        200
    );
    let fit = send(
        &app,
        Method::POST,
        &format!("{recording}/fits"),
        "r12",
        Some(json!({"side": "right"})),
    )
    .await;
    assert_eq!(fit.status(), 201);
    let fit = location(&fit);
    let csv = format!("{fit}/curves.csv");
    assert_eq!(
        send(&app, Method::GET, &csv, "r13", None).await.status(),
        200
    );
    let simulated = send(
        &app,
        Method::POST,
        "/api/v1/simulate",
        "r14",
        Some(json!({"samples": 12})),
    )
    .await;
    assert_eq!(simulated.status(), 200);
    assert_eq!(
        send(&app, Method::DELETE, &fit, "r15", None).await.status(),
        204
    );
    assert_eq!(
        send(&app, Method::GET, &fit, "r16", None).await.status(),
        410
    );
    // Outside /api/v1: not recorded.
    assert_eq!(app.get("/healthz").await.status(), 200);

    let rows = all_rows(&app, "").await;
    assert_eq!(
        summary(&rows),
        vec![
            row("patient.create", &patient, "ok", 201, "r01"),
            row("patient.create", "/api/v1/patients", "failed", 409, "r02"),
            row("patient.read", &patient, "ok", 200, "r03"),
            // Query values are never stored (issue 19): the names only.
            row(
                "patient.list",
                "/api/v1/patients?q=~&limit=~",
                "ok",
                200,
                "r04"
            ),
            row("patient.update", &patient, "failed", 415, "r05"),
            row("patient.update", &patient, "ok", 200, "r06"),
            row("patient.read", missing, "failed", 404, "r07"),
            row("session.create", &session, "ok", 201, "r08"),
            row("recording.upload", &recording, "ok", 201, "r09"),
            row("recording.read", &recording, "ok", 200, "r10"),
            row("recording.file", &file, "ok", 200, "r11"),
            row("fit.create", &fit, "ok", 201, "r12"),
            row("fit.export", &csv, "ok", 200, "r13"),
            row("simulation.run", "/api/v1/simulate", "ok", 200, "r14"),
            row("fit.delete", &fit, "ok", 204, "r15"),
            row("fit.read", &fit, "failed", 410, "r16"),
        ]
    );
    the_actor(&rows);
    for r in &rows {
        assert_eq!(r["clinic_id"], DEFAULT_CLINIC, "{r}");
        assert_eq!(r["client"], "127.0.0.1", "{r}");
        let at = r["at"].as_str().unwrap();
        assert!(
            at.len() == 24 && at.ends_with('Z') && at.as_bytes()[10] == b'T',
            "{at}"
        );
    }
    // The listing itself was recorded once answered.
    let listed = all_rows(&app, "action=audit.list").await;
    assert_eq!(listed.len(), 1);
    assert_eq!(listed[0]["resource"], "/api/v1/audit?");
}

/// The other writes (each recorded in its own transaction) and a replayed create.
#[tokio::test]
async fn every_write_of_patient_data_has_its_row() {
    use reqwest::Method;
    let app = spawn_app().await;
    let session = app.create_session("P1").await;
    let patient: Value = app.get_json(&session).await;
    let patient = format!(
        "/api/v1/patients/{}",
        patient["patient_id"].as_str().unwrap()
    );
    let upload = app
        .upload(
            &session,
            "filename=t.mot",
            read(&fixture("layouts/opencap_rajagopal.mot")),
        )
        .await;
    assert_eq!(upload.status(), 201);
    let recording = location(&upload);
    let profile = send(
        &app,
        Method::POST,
        "/api/v1/profiles",
        "w1",
        Some(json!({"name": "slotted", "adjustable": [
            {"dimension": "FG", "min_mm": 60, "max_mm": 200, "step_mm": 5}]})),
    )
    .await;
    assert_eq!(profile.status(), 201, "{:?}", profile.text().await);
    let profile = location(&profile);
    let patch = |path: &str, id: &str, body: Value| {
        app.client
            .patch(app.url(path))
            .header("x-request-id", id)
            .header("content-type", "application/merge-patch+json")
            .body(body.to_string())
            .send()
    };
    assert_eq!(
        patch(&profile, "w2", json!({"name": "wide"}))
            .await
            .unwrap()
            .status(),
        200
    );
    assert_eq!(
        patch(&session, "w3", json!({"notes": "n"}))
            .await
            .unwrap()
            .status(),
        200
    );
    let replayed = || {
        app.client
            .post(app.url("/api/v1/patients"))
            .header("x-request-id", "w4")
            .header("idempotency-key", "k-1")
            .json(&json!({"identifier": "P2"}))
            .send()
    };
    let first = replayed().await.unwrap();
    assert_eq!(first.status(), 201);
    let second = location(&first);
    let again = replayed().await.unwrap();
    assert_eq!(again.headers()["idempotent-replayed"], "true");
    for (path, id) in [
        (&profile, "w5"),
        (&recording, "w6"),
        (&session, "w7"),
        (&patient, "w8"),
    ] {
        assert_eq!(
            send(&app, Method::DELETE, path, id, None).await.status(),
            204
        );
    }
    let rows = all_rows(&app, "outcome=ok").await;
    let rows: Vec<_> = summary(&rows)
        .into_iter()
        .filter(|r| r.4.starts_with('w'))
        .collect();
    assert_eq!(
        rows,
        vec![
            row("profile.create", &profile, "ok", 201, "w1"),
            row("profile.update", &profile, "ok", 200, "w2"),
            row("session.update", &session, "ok", 200, "w3"),
            row("patient.create", &second, "ok", 201, "w4"),
            // The replay read the first answer again: recorded as an access to the route.
            row("patient.create", "/api/v1/patients", "ok", 201, "w4"),
            row("profile.delete", &profile, "ok", 204, "w5"),
            row("recording.delete", &recording, "ok", 204, "w6"),
            row("session.delete", &session, "ok", 204, "w7"),
            row("patient.delete", &patient, "ok", 204, "w8"),
        ]
    );
}

#[tokio::test]
async fn a_request_without_an_id_gets_one_and_its_row_has_it() {
    let app = spawn_app().await;
    let answer = app.get("/api/v1/patients").await;
    let given = answer.headers()["x-request-id"]
        .to_str()
        .unwrap()
        .to_string();
    assert!(!given.is_empty());
    let rows = all_rows(&app, "action=patient.list").await;
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["request_id"], given.as_str());
}

#[tokio::test]
async fn filters_select_rows_and_pages_cover_them_once() {
    let app = spawn_app().await;
    let a = app.create_patient("A").await;
    let b = app.create_patient("B").await;
    for path in [&a, &b, &a, &format!("{a}/sessions")] {
        assert_eq!(app.get(path).await.status(), 200);
    }
    let everything = all_rows(&app, "").await;
    assert_eq!(everything.len(), 6);

    let exact = all_rows(&app, &format!("resource={a}")).await;
    assert_eq!(
        summary(&exact)
            .iter()
            .map(|r| r.0.as_str())
            .collect::<Vec<_>>(),
        ["patient.create", "patient.read", "patient.read"]
    );
    let prefix = all_rows(&app, &format!("resource_prefix={a}")).await;
    assert_eq!(prefix.len(), 4, "the patient and its sessions' list");
    assert_eq!(prefix[3]["resource"], format!("{a}/sessions"));
    assert_eq!(all_rows(&app, "action=patient.read").await.len(), 3);
    assert_eq!(
        all_rows(&app, "resource_prefix=/api/v1/sessions")
            .await
            .len(),
        0
    );
    assert_eq!(all_rows(&app, "actor=user:nobody").await.len(), 0);
    assert_eq!(all_rows(&app, "outcome=failed").await.len(), 0);
    let actor = the_actor(&everything);
    let of_actor = all_rows(&app, &format!("actor={actor}")).await;
    let now = all_rows(&app, "").await;
    assert_eq!(now.len(), of_actor.len() + 1, "the first listing's own row");
    assert_eq!(&now[..of_actor.len()], &of_actor[..]);

    // `since`: the rows at or after a row's own time; an offset counts.
    let third_at = everything[2]["at"].as_str().unwrap().to_string();
    let since = all_rows(&app, &format!("since={third_at}&action=patient.read")).await;
    assert_eq!(since, everything[2..5].to_vec());
    let far = all_rows(&app, "since=2999-01-01T00:00:00%2B01:00").await;
    assert!(far.is_empty());
    let long_ago = all_rows(
        &app,
        "since=2000-01-01T00:00:00-05:00&action=patient.create",
    )
    .await;
    assert_eq!(long_ago, everything[..2].to_vec());

    // Pages of 1 and of 4 give the same rows as one page, each once, in order.
    let patients = "resource_prefix=/api/v1/patients";
    assert_eq!(all_rows(&app, patients).await, everything);
    assert_eq!(
        all_rows(&app, &format!("limit=1&{patients}")).await,
        everything
    );
    assert_eq!(
        all_rows(&app, &format!("limit=4&{patients}")).await,
        everything
    );

    for (query, field) in [
        ("since=yesterday", "since"),
        ("since=2026-02-30T00:00:00Z", "since"),
        ("outcome=maybe", "outcome"),
        ("limit=500", "limit"),
        ("cursor=xyz", "cursor"),
        ("resource=", "resource"),
        ("who=me", "who"),
    ] {
        let answer = app.get(&format!("/api/v1/audit?{query}")).await;
        let body = problem(answer, 400, "bad-request").await;
        assert_eq!(error_fields(&body), [field], "{query}");
    }
    // Each refused listing is recorded too.
    assert_eq!(
        all_rows(&app, "action=audit.list&outcome=failed")
            .await
            .len(),
        7
    );
}

/// A change and its audit row are one transaction: when the row cannot be written (a trigger
/// the test adds refuses rows with one request id), the change is not there either, and the
/// request is not answered as done; the same request afterwards commits both.
#[tokio::test]
async fn a_change_and_its_row_commit_together_or_not_at_all() {
    let app = spawn_app().await;
    let db = crate::support::raw_database(&app).await;
    sqlx::query(
        "CREATE TRIGGER test_refuse BEFORE INSERT ON audit_log \
         WHEN NEW.request_id = 'refused' BEGIN SELECT RAISE(ABORT, 'refused by the test'); END",
    )
    .execute(&db)
    .await
    .unwrap();
    let create = |id: &'static str| {
        app.client
            .post(app.url("/api/v1/patients"))
            .header("x-request-id", id)
            .json(&json!({"identifier": "ATOMIC"}))
            .send()
    };
    let refused = create("refused").await.unwrap();
    // The change failed with its row, and the failure's own row could not be written: 503.
    problem(refused, 503, "unavailable").await;
    let patients: Value = app.get_json("/api/v1/patients").await;
    assert_eq!(
        patients["items"],
        json!([]),
        "the patient went with its row"
    );
    let (count,): (i64,) = sqlx::query_as("SELECT count(*) FROM patients")
        .fetch_one(&db)
        .await
        .unwrap();
    assert_eq!(count, 0);
    let (rows,): (i64,) =
        sqlx::query_as("SELECT count(*) FROM audit_log WHERE request_id = 'refused'")
            .fetch_one(&db)
            .await
            .unwrap();
    assert_eq!(rows, 0);

    let accepted = create("accepted").await.unwrap();
    assert_eq!(accepted.status(), 201);
    let patient = location(&accepted);
    let rows = all_rows(&app, &format!("resource={patient}")).await;
    assert_eq!(
        summary(&rows),
        vec![row("patient.create", &patient, "ok", 201, "accepted")]
    );

    // A read whose row cannot be written is not served.
    let read = app
        .client
        .get(app.url(&patient))
        .header("x-request-id", "refused")
        .send()
        .await
        .unwrap();
    let body = problem(read, 503, "unavailable").await;
    assert!(body.get("identifier").is_none(), "{body}");
}

/// The table refuses UPDATE and DELETE through any connection, not only the service's.
#[tokio::test]
async fn the_database_refuses_to_change_or_delete_audit_rows() {
    let app = spawn_app().await;
    app.create_patient("P1").await;
    assert_eq!(app.get("/api/v1/patients").await.status(), 200);
    let db = crate::support::raw_database(&app).await;
    let before: Vec<(i64, String, String)> =
        sqlx::query_as("SELECT seq, action, resource FROM audit_log ORDER BY seq")
            .fetch_all(&db)
            .await
            .unwrap();
    assert_eq!(before.len(), 2);
    for (sql, message) in [
        (
            "UPDATE audit_log SET resource = '/elsewhere'",
            "rows cannot be changed",
        ),
        (
            "DELETE FROM audit_log WHERE seq = 1",
            "rows cannot be deleted",
        ),
        ("DELETE FROM audit_log", "rows cannot be deleted"),
    ] {
        let error = sqlx::query(sql).execute(&db).await.unwrap_err();
        assert!(error.to_string().contains(message), "{sql}: {error}");
    }
    let after: Vec<(i64, String, String)> =
        sqlx::query_as("SELECT seq, action, resource FROM audit_log ORDER BY seq")
            .fetch_all(&db)
            .await
            .unwrap();
    assert_eq!(after, before);
}

/// Another clinic's rows (written through the store: accounts, which make clinics, are not on
/// this branch yet) are not in this clinic's trail, and its own list holds only its rows.
#[tokio::test]
async fn a_clinic_sees_only_its_own_rows() {
    let app = spawn_app().await;
    app.create_patient("OURS").await;
    let other = ClinicId("00000000-0000-4000-8000-0000000000c2".into());
    let db = crate::support::raw_database(&app).await;
    sqlx::query(
        "INSERT INTO clinics (id, name, created_at, updated_at) VALUES (?, 'Other', 'x', 'x')",
    )
    .bind(&other.0)
    .execute(&db)
    .await
    .unwrap();
    let store = Store::open(&app.dir.path().join("exofit.db"))
        .await
        .unwrap();
    let theirs = Caller {
        actor: "user:their-admin".into(),
        actor_name: Some("their admin".into()),
        request_id: Some("theirs".into()),
        client: None,
    };
    for n in 0..3 {
        let entry = Entry {
            detail: None,
            ..theirs.entry(
                &other,
                AuditAction::PatientRead,
                format!("/api/v1/patients/theirs-{n}"),
                Outcome::Ok,
                200,
            )
        };
        store.append_audit(&entry).await.unwrap();
    }
    let ours = all_rows(&app, "").await;
    assert_eq!(ours.len(), 1);
    assert_eq!(ours[0]["action"], "patient.create");
    assert!(all_rows(&app, "actor=user:their-admin").await.is_empty());
    let their_page = store
        .audit_log(&other, &AuditFilter::default(), 10, None)
        .await
        .unwrap();
    assert_eq!(their_page.items.len(), 3);
    assert!(their_page.items.iter().all(|r| {
        r.clinic_id.as_deref() == Some(other.0.as_str()) && r.actor == "user:their-admin"
    }));
    store.close().await;
    assert_eq!(StatusCode::OK, app.get("/api/v1/patients").await.status());
}

/// The admin API's changes (a user, a token made and revoked) and a password change write
/// their rows in their own transactions: one row each, naming what changed, and nothing
/// more from the middleware.
#[tokio::test]
async fn account_changes_have_their_rows() {
    let app = spawn_app().await;
    let password = crate::support::TEST_PASSWORD;
    let user = send(
        &app,
        reqwest::Method::POST,
        "/api/v1/users",
        "acct-user",
        Some(json!({"name": "carol", "role": "viewer", "password": password})),
    )
    .await;
    assert_eq!(user.status(), StatusCode::CREATED);
    let user: Value = user.json().await.unwrap();
    let token = send(
        &app,
        reqwest::Method::POST,
        "/api/v1/tokens",
        "acct-token",
        Some(json!({"name": "lab import", "role": "clinician"})),
    )
    .await;
    assert_eq!(token.status(), StatusCode::CREATED);
    let token: Value = token.json().await.unwrap();
    let token_id = token["token"]["id"].as_str().unwrap().to_string();
    let revoked = send(
        &app,
        reqwest::Method::DELETE,
        &format!("/api/v1/tokens/{token_id}"),
        "acct-revoke",
        None,
    )
    .await;
    assert_eq!(revoked.status(), StatusCode::NO_CONTENT);

    let session = app.signed_in("dora", exofit::access::Role::Clinician).await;
    let changed = app
        .anonymous()
        .post(app.url("/api/v1/auth/password"))
        .header("x-request-id", "acct-password")
        .header("cookie", session.cookie_header())
        .header("x-csrf-token", &session.csrf_token)
        .header("content-type", "application/json")
        .body(
            json!({"current_password": password, "new_password": "a brand new passphrase 7"})
                .to_string(),
        )
        .send()
        .await
        .unwrap();
    assert_eq!(changed.status(), StatusCode::NO_CONTENT);

    let db = crate::support::raw_database(&app).await;
    for (request, action, resource, status) in [
        (
            "acct-user",
            "user.create",
            format!("/api/v1/users/{}", user["id"].as_str().unwrap()),
            201,
        ),
        (
            "acct-token",
            "token.create",
            format!("/api/v1/tokens/{token_id}"),
            201,
        ),
        (
            "acct-revoke",
            "token.delete",
            format!("/api/v1/tokens/{token_id}"),
            204,
        ),
        ("acct-password", "auth.password", String::new(), 204),
    ] {
        let rows: Vec<(String, String, i64, String)> = sqlx::query_as(
            "SELECT action, resource, status, actor FROM audit_log WHERE request_id = ?",
        )
        .bind(request)
        .fetch_all(&db)
        .await
        .unwrap();
        assert_eq!(rows.len(), 1, "{request}: {rows:?}");
        let (found_action, found_resource, found_status, actor) = &rows[0];
        assert_eq!(found_action, action, "{request}");
        assert_eq!(*found_status, status, "{request}");
        if request == "acct-password" {
            assert!(actor.starts_with("user:"), "{actor}");
            assert_eq!(found_resource, &format!("/api/v1/users/{}", &actor[5..]));
        } else {
            assert_eq!(found_resource, &resource, "{request}");
            assert!(actor.starts_with("token:"), "{actor}");
        }
    }
}

/// Denied attempts leave their rows wherever the gate answers them: a token tried on a path
/// outside the API's own (`/api/x`), a method no route knows, a failed sign-in as an existing
/// user (a row of that user's clinic, which its admins see) and as a name nobody has (no
/// clinic).
#[tokio::test]
async fn denied_attempts_anywhere_the_gate_guards_have_rows() {
    let app = spawn_app().await;
    let bad = "Bearer exo_AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA";
    let probe = app
        .anonymous()
        .get(app.url("/api/x"))
        .header("authorization", bad)
        .header("x-request-id", "probe-outside")
        .send()
        .await
        .unwrap();
    assert_eq!(probe.status(), StatusCode::UNAUTHORIZED);
    let odd = app
        .anonymous()
        .request(
            reqwest::Method::from_bytes(b"1PURGE").unwrap(),
            app.url("/api/v1/patients"),
        )
        .header("x-request-id", "probe-method")
        .send()
        .await
        .unwrap();
    assert_eq!(odd.status(), StatusCode::UNAUTHORIZED);

    app.signed_in("erin", exofit::access::Role::Viewer).await;
    for (id, name) in [("wrong-erin", "erin"), ("wrong-nobody", "nobody")] {
        let failed = app
            .anonymous()
            .post(app.url("/api/v1/auth/sign-in"))
            .header("x-request-id", id)
            .header("content-type", "application/json")
            .body(json!({"name": name, "password": "not the password at all"}).to_string())
            .send()
            .await
            .unwrap();
        assert_eq!(failed.status(), StatusCode::UNAUTHORIZED);
    }

    let db = crate::support::raw_database(&app).await;
    for (id, action, clinic) in [
        ("probe-outside", "api.get", None),
        ("probe-method", "api.other", None),
        ("wrong-erin", "auth.sign_in", Some(DEFAULT_CLINIC)),
        ("wrong-nobody", "auth.sign_in", None),
    ] {
        let rows: Vec<(String, String, Option<String>, i64)> = sqlx::query_as(
            "SELECT action, outcome, clinic_id, status FROM audit_log WHERE request_id = ?",
        )
        .bind(id)
        .fetch_all(&db)
        .await
        .unwrap();
        assert_eq!(
            rows,
            vec![(
                action.to_string(),
                "denied".to_string(),
                clinic.map(str::to_string),
                401
            )],
            "{id}"
        );
    }
    // The clinic's admin sees the attempt on its user.
    let rows = all_rows(&app, "action=auth.sign_in&outcome=denied").await;
    assert_eq!(rows.len(), 1, "{rows:?}");
    assert_eq!(rows[0]["request_id"], "wrong-erin");
    assert!(rows[0]["detail"].as_str().unwrap().contains("erin"));
}

/// A sign-in and a sign-out change sessions: each writes its one row in its own transaction,
/// naming the user and the user's clinic.
#[tokio::test]
async fn sign_in_and_sign_out_have_their_rows() {
    let app = spawn_app().await;
    app.signed_in("frank", exofit::access::Role::Viewer).await;
    let signed_in = app
        .anonymous()
        .post(app.url("/api/v1/auth/sign-in"))
        .header("x-request-id", "frank-in")
        .header("content-type", "application/json")
        .body(json!({"name": "frank", "password": crate::support::TEST_PASSWORD}).to_string())
        .send()
        .await
        .unwrap();
    assert_eq!(signed_in.status(), StatusCode::OK);
    let cookies: Vec<String> = signed_in
        .headers()
        .get_all("set-cookie")
        .iter()
        .map(|v| v.to_str().unwrap().split(';').next().unwrap().to_string())
        .collect();
    let body: Value = signed_in.json().await.unwrap();
    let signed_out = app
        .anonymous()
        .post(app.url("/api/v1/auth/sign-out"))
        .header("x-request-id", "frank-out")
        .header("cookie", cookies.join("; "))
        .header("x-csrf-token", body["csrf_token"].as_str().unwrap())
        .send()
        .await
        .unwrap();
    assert_eq!(signed_out.status(), StatusCode::NO_CONTENT);

    let db = crate::support::raw_database(&app).await;
    let user = format!("user:{}", body["user"]["id"].as_str().unwrap());
    for (id, action, status) in [
        ("frank-in", "auth.sign_in", 200),
        ("frank-out", "auth.sign_out", 204),
    ] {
        let rows: Vec<(String, String, Option<String>, i64, String)> = sqlx::query_as(
            "SELECT action, actor, clinic_id, status, outcome FROM audit_log WHERE request_id = ?",
        )
        .bind(id)
        .fetch_all(&db)
        .await
        .unwrap();
        assert_eq!(
            rows,
            vec![(
                action.to_string(),
                user.clone(),
                Some(DEFAULT_CLINIC.to_string()),
                status,
                "ok".to_string()
            )],
            "{id}"
        );
    }
}
