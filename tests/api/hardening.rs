//! The second security round (issue 19): nothing of a query string in the log or the audit
//! trail (items 1 and 2), HSTS behind HTTPS (item 7), client request ids kept only when short
//! and plain (item 8).

use std::io::{BufRead, BufReader};
use std::process::Command;

use exofit::http::AppConfig;
use serde_json::Value;

use crate::support::{client_with, spawn_app, spawn_app_with};

/// What the patient search and a token in a URL must never leave behind.
const SECRETS: [&str; 2] = ["Smith", "s3cr3t-token-in-the-url"];

#[tokio::test]
async fn query_values_reach_neither_the_audit_trail_nor_its_answer() {
    let app = spawn_app().await;
    let search = app.get("/api/v1/patients?q=Smith&limit=5").await;
    assert_eq!(search.status(), 200);
    let refused = client_with(None)
        .get(app.url("/api/v1/patients?access_token=s3cr3t-token-in-the-url"))
        .send()
        .await
        .unwrap();
    assert_eq!(refused.status(), 401);
    // Every row of the table, the anonymous attempt's (no clinic) included.
    let db = crate::support::raw_database(&app).await;
    let rows: Vec<(String, String)> =
        sqlx::query_as("SELECT resource, COALESCE(detail, '') FROM audit_log ORDER BY seq")
            .fetch_all(&db)
            .await
            .unwrap();
    let resources: Vec<&str> = rows.iter().map(|(r, _)| r.as_str()).collect();
    assert!(
        resources.contains(&"/api/v1/patients?q=~&limit=~"),
        "{resources:?}"
    );
    // The anonymous attempt is recorded too, with the parameter's name only.
    assert!(
        resources.contains(&"/api/v1/patients?access_token=~"),
        "{resources:?}"
    );
    let text = format!("{rows:?}");
    for secret in SECRETS {
        assert!(!text.contains(secret), "{secret} stored: {text}");
    }
    // The clinic's own listing shows the search the same way.
    let listed = app.get_json("/api/v1/audit?limit=100").await.to_string();
    assert!(!listed.contains("Smith"), "{listed}");
}

#[tokio::test]
async fn the_server_log_has_the_path_and_never_a_query_value() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = crate::support::serve_process(dir.path(), &["--bind", "127.0.0.1:0"], "info");
    // The address is on stdout (the setup link); the log on stderr.
    let mut out = BufReader::new(child.stdout.take().unwrap()).lines();
    let address = loop {
        let line = out.next().expect("serve prints its address").unwrap();
        if let Some(rest) = line.split(" at http://").nth(1) {
            break rest.split('/').next().unwrap().to_string();
        }
    };
    std::thread::spawn(move || for _ in out {});
    let (lines, log) = std::sync::mpsc::channel();
    let err = BufReader::new(child.stderr.take().unwrap());
    std::thread::spawn(move || {
        for line in err.lines().map_while(Result::ok) {
            let _ = lines.send(line);
        }
    });
    let base = format!("http://{address}");
    for path in [
        "/api/v1/patients?q=Smith",
        "/api/v1/patients?access_token=s3cr3t-token-in-the-url",
        "/healthz?done=1",
    ] {
        client_with(None)
            .get(format!("{base}{path}"))
            .send()
            .await
            .unwrap();
    }
    // Read the log up to the last request's line.
    let mut seen = Vec::new();
    while !seen.iter().any(|l: &String| l.contains("/healthz?done=~")) {
        let line = log
            .recv_timeout(std::time::Duration::from_secs(20))
            .unwrap_or_else(|_| panic!("no log line for the last request: {seen:#?}"));
        seen.push(line);
    }
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    child.wait().unwrap();
    let text = seen.join("\n");
    assert!(text.contains("/api/v1/patients?q=~"), "{text}");
    for secret in SECRETS {
        assert!(!text.contains(secret), "{secret} logged: {text}");
    }
}

#[tokio::test]
async fn behind_https_every_answer_says_to_stay_on_https() {
    let plain = spawn_app().await;
    let answer = plain.get("/healthz").await;
    assert!(answer.headers().get("strict-transport-security").is_none());
    let https = spawn_app_with(AppConfig {
        secure_cookies: true,
        ..AppConfig::default()
    })
    .await;
    for path in [
        "/healthz",
        "/api/v1/patients",
        "/index.html",
        "/no-such-page",
    ] {
        let answer = https.get(path).await;
        assert_eq!(
            answer.headers()["strict-transport-security"],
            "max-age=31536000",
            "{path}"
        );
    }
}

#[tokio::test]
async fn a_long_or_odd_request_id_is_replaced_and_a_plain_one_kept() {
    let app = spawn_app().await;
    let id_of = |answer: &reqwest::Response| {
        answer.headers()["x-request-id"]
            .to_str()
            .unwrap()
            .to_string()
    };
    let kept = app
        .get_with_request_id("/api/v1/patients", "clinic-app.42_a")
        .await;
    assert_eq!(id_of(&kept), "clinic-app.42_a");
    let long = "x".repeat(8000);
    for given in [long.as_str(), "has space", "x;y"] {
        let answer = app.get_with_request_id("/api/v1/patients", given).await;
        let id = id_of(&answer);
        assert_ne!(id, given);
        // A UUID made for it.
        assert_eq!(id.len(), 36, "{id}");
        assert_eq!(id.matches('-').count(), 4, "{id}");
    }
    let rows: Value = app.get_json("/api/v1/audit?limit=100").await;
    for row in rows["items"].as_array().unwrap() {
        let id = row["request_id"].as_str().unwrap_or("");
        assert!(id.len() <= 64, "{id}");
    }
}

#[tokio::test]
async fn a_double_slash_is_no_redirect_and_links_out_of_the_web_folder_are_not_followed() {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let outside = tempfile::tempdir().unwrap();
    std::fs::write(outside.path().join("secret.txt"), "not for the web").unwrap();
    let web = tempfile::tempdir().unwrap();
    std::fs::write(
        web.path().join("index.html"),
        "<!doctype html><title>x</title>",
    )
    .unwrap();
    std::fs::create_dir(web.path().join("js")).unwrap();
    std::fs::write(web.path().join("js/app.js"), "// app").unwrap();
    std::os::unix::fs::symlink(
        outside.path().join("secret.txt"),
        web.path().join("leak.txt"),
    )
    .unwrap();
    let app = spawn_app_with(AppConfig {
        web_dir: web.path().to_path_buf(),
        ..AppConfig::default()
    })
    .await;
    // Raw, so that no client library tidies the path.
    let raw = |path: &'static str| async move {
        let mut stream = tokio::net::TcpStream::connect(app.address).await.unwrap();
        let request = format!("GET {path} HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n");
        stream.write_all(request.as_bytes()).await.unwrap();
        let mut answer = Vec::new();
        stream.read_to_end(&mut answer).await.unwrap();
        String::from_utf8_lossy(&answer).to_string()
    };
    for path in ["//js", "//evil.example/"] {
        let answer = raw(path).await;
        assert!(answer.starts_with("HTTP/1.1 404"), "{path}: {answer}");
        assert!(!answer.to_lowercase().contains("location:"), "{answer}");
    }
    let leak = raw("/leak.txt").await;
    assert!(leak.starts_with("HTTP/1.1 404"), "{leak}");
    assert!(!leak.contains("not for the web"), "{leak}");
    // The folder's own files are served as before, a folder redirected to its slash form.
    assert!(raw("/js/app.js").await.starts_with("HTTP/1.1 200"));
    let folder = raw("/js").await;
    assert!(folder.starts_with("HTTP/1.1 307"), "{folder}");
    assert!(folder.to_lowercase().contains("location: /js/"), "{folder}");
}

#[tokio::test]
async fn a_key_given_twice_is_refused_naming_it_on_every_body() {
    let app = spawn_app().await;
    for (path, body, key) in [
        (
            "/api/v1/tokens",
            r#"{"name": "sync", "role": "viewer", "role": "admin"}"#,
            "role",
        ),
        (
            "/api/v1/patients",
            r#"{"identifier": "P-1", "identifier": "P-2"}"#,
            "identifier",
        ),
        (
            "/api/v1/simulate",
            r#"{"samples": 12, "geometry": {"FG": 90, "FG": 120}}"#,
            "geometry.FG",
        ),
    ] {
        let answer = app
            .client
            .post(app.url(path))
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap();
        assert_eq!(answer.status(), 400, "{path}");
        let problem: Value = answer.json().await.unwrap();
        assert_eq!(problem["errors"][0]["field"], key, "{problem}");
        assert_eq!(problem["errors"][0]["code"], "duplicate_key", "{problem}");
    }
    // Nothing was made: no admin token, no patient.
    let tokens = app.get_json("/api/v1/tokens").await;
    assert!(!tokens.to_string().contains("\"sync\""), "{tokens}");
    let patients = app.get_json("/api/v1/patients").await;
    assert_eq!(patients["items"], serde_json::json!([]));
}

#[tokio::test]
async fn a_failed_sign_in_keeps_the_name_only_when_it_is_a_users() {
    let app = spawn_app().await;
    app.signed_in("erin", exofit::access::Role::Viewer).await;
    let typed_into_the_name_field = "correct horse battery staple";
    for name in ["erin", typed_into_the_name_field] {
        let answer = client_with(None)
            .post(app.url("/api/v1/auth/sign-in"))
            .json(&serde_json::json!({"name": name, "password": "not the password at all"}))
            .send()
            .await
            .unwrap();
        assert_eq!(answer.status(), 401);
    }
    let db = crate::support::raw_database(&app).await;
    let details: Vec<(Option<String>,)> = sqlx::query_as(
        "SELECT detail FROM audit_log WHERE action = 'auth.sign_in' AND outcome = 'denied' \
         ORDER BY seq",
    )
    .fetch_all(&db)
    .await
    .unwrap();
    let details: Vec<String> = details
        .into_iter()
        .map(|(d,)| d.unwrap_or_default())
        .collect();
    assert_eq!(details.len(), 2, "{details:?}");
    assert!(details[0].contains("user name \"erin\""), "{details:?}");
    assert!(
        details[1].contains("a user name no user has"),
        "{details:?}"
    );
    let everything: Vec<(String,)> =
        sqlx::query_as("SELECT COALESCE(detail, '') || resource FROM audit_log")
            .fetch_all(&db)
            .await
            .unwrap();
    assert!(
        !format!("{everything:?}").contains("horse"),
        "{everything:?}"
    );
}

#[tokio::test]
async fn an_idempotency_key_is_its_callers_own_and_a_replay_is_audited_as_one() {
    use exofit::access::Role;
    let app = spawn_app().await;
    let (first, second) = (
        client_with(Some(&app.new_token(Role::Clinician).await)),
        client_with(Some(&app.new_token(Role::Clinician).await)),
    );
    let create = |client: &reqwest::Client, identifier: &str| {
        client
            .post(app.url("/api/v1/patients"))
            .header("idempotency-key", "the-same-key")
            .json(&serde_json::json!({"identifier": identifier}))
            .send()
    };
    let made = create(&first, "P-100").await.unwrap();
    assert_eq!(made.status(), 201);
    let replayed = create(&first, "P-100").await.unwrap();
    assert_eq!(replayed.status(), 201);
    assert_eq!(replayed.headers()["idempotent-replayed"], "true");
    // Another caller with the same key and body: its own request, run (the identifier is
    // taken: 409), never the first caller's answer.
    let other = create(&second, "P-100").await.unwrap();
    assert!(other.headers().get("idempotent-replayed").is_none());
    assert_eq!(other.status(), 409);
    let db = crate::support::raw_database(&app).await;
    let rows: Vec<(i64, String)> = sqlx::query_as(
        "SELECT status, COALESCE(detail, '') FROM audit_log WHERE action = 'patient.create' \
         ORDER BY seq",
    )
    .fetch_all(&db)
    .await
    .unwrap();
    assert_eq!(rows.len(), 3, "{rows:?}");
    assert_eq!(rows[0], (201, String::new()));
    assert_eq!(rows[1].0, 201);
    assert!(rows[1].1.starts_with("a replay"), "{rows:?}");
    assert_eq!(rows[2], (409, String::new()));
}
