//! The `exofit serve` binary itself: configuration from the environment, the demo data,
//! and a clean stop on SIGTERM.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::support::repository;

/// Starts `exofit serve` on port 0 with `EXOFIT_DB` pointing at `db`; returns the child and
/// the address it logged.
fn start(db: &std::path::Path, args: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_exofit"))
        .arg("serve")
        .args(args)
        .env("EXOFIT_BIND", "127.0.0.1:0")
        .env("EXOFIT_DB", db)
        .env("EXOFIT_WEB", repository().join("web"))
        .env("RUST_LOG", "info")
        .env("NO_COLOR", "1")
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("exofit serve starts");
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let address = loop {
        let line = lines
            .next()
            .expect("exofit serve logs that it listens")
            .unwrap();
        if let Some(rest) = line.split("listening on http://").nth(1) {
            break rest.split('/').next().unwrap().to_string();
        }
    };
    // Keep draining the log so the server never blocks on a full pipe.
    std::thread::spawn(move || for _ in lines {});
    (child, address)
}

/// SIGTERM, then the exit status (killed, and the test failed, if it takes over 30 s).
fn terminate(mut child: Child) -> std::process::ExitStatus {
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("exofit serve did not stop within 30 s of SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `exofit token create` on `db`: a new viewer token of its one clinic (as an operator makes one).
fn create_token(db: &std::path::Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_exofit"))
        .args([
            "token",
            "create",
            "--name",
            "binary test",
            "--role",
            "viewer",
            "--db",
        ])
        .arg(db)
        .output()
        .expect("exofit token create runs");
    assert!(out.status.success(), "{out:?}");
    String::from_utf8(out.stdout).unwrap().trim().to_string()
}

/// The first recording of a patient's first session (as the list shows it).
async fn first_recording(address: &str, token: &str, patient: &str) -> Value {
    let sessions = get(
        address,
        token,
        &format!("/api/v1/patients/{patient}/sessions"),
    )
    .await;
    let session = sessions["items"][0]["id"].as_str().unwrap().to_string();
    let recordings = get(
        address,
        token,
        &format!("/api/v1/sessions/{session}/recordings"),
    )
    .await;
    recordings["items"][0].clone()
}

async fn get(address: &str, token: &str, path: &str) -> Value {
    // No kept-alive connection: each request closes its own.
    let client = reqwest::Client::builder()
        .pool_max_idle_per_host(0)
        .build()
        .unwrap();
    let response = client
        .get(format!("http://{address}{path}"))
        .bearer_auth(token)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200, "{path}");
    response.json().await.unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn serve_demo_fills_an_empty_database_once_and_stops_cleanly_on_sigterm() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("demo.db");
    let (child, address) = start(&db, &["--demo"]);
    let token = create_token(&db);
    let patients = get(&address, &token, "/api/v1/patients").await;
    let items = patients["items"].as_array().unwrap();
    assert_eq!(items.len(), 2);
    assert_eq!(items[0]["identifier"], "DEMO-001");
    assert_eq!(items[1]["identifier"], "DEMO-002");
    let winter = first_recording(&address, &token, items[0]["id"].as_str().unwrap()).await;
    assert_eq!(winter["file_name"], "sagittal_angles.csv");
    // DEMO-002: the Vicon trial, both legs, with the file's foot-off events; fitted on both.
    let vicon = first_recording(&address, &token, items[1]["id"].as_str().unwrap()).await;
    let recording = vicon["id"].as_str().unwrap();
    let analysis =
        &get(&address, &token, &format!("/api/v1/recordings/{recording}")).await["analysis"];
    assert!(analysis["toe_off_percent"]["left"].is_f64(), "{analysis}");
    assert!(analysis["toe_off_percent"]["right"].is_f64(), "{analysis}");
    let fits = get(
        &address,
        &token,
        &format!("/api/v1/recordings/{recording}/fits"),
    )
    .await;
    let fit = fits["items"][0]["id"].as_str().unwrap().to_string();
    let fit = get(&address, &token, &format!("/api/v1/fits/{fit}")).await;
    assert_eq!(
        fit["result"]["fit"]["legs"].as_array().unwrap().len(),
        2,
        "{fit}"
    );
    let status = tokio::task::spawn_blocking(move || terminate(child))
        .await
        .unwrap();
    assert!(status.success(), "{status:?}");

    // Again with --demo: the database has a patient, so nothing is added.
    let (child, address) = start(&db, &["--demo"]);
    let patients = get(&address, &token, "/api/v1/patients").await;
    assert_eq!(patients["items"].as_array().unwrap().len(), 2);
    let status = tokio::task::spawn_blocking(move || terminate(child))
        .await
        .unwrap();
    assert!(status.success(), "{status:?}");
}

#[test]
fn serve_refuses_a_database_it_cannot_open_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("missing/dir/x.db");
    let out = Command::new(env!("CARGO_BIN_EXE_exofit"))
        .args(["serve", "--bind", "127.0.0.1:0"])
        .arg("--db")
        .arg(&db)
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("missing/dir/x.db"), "{stderr}");
}

#[test]
fn a_sigterm_as_soon_as_it_listens_stops_it_cleanly() {
    // The signal handlers are registered before the database opens: a SIGTERM sent the moment
    // the server logs its address is a clean stop (exit 0), not the default action's kill.
    let dir = tempfile::tempdir().unwrap();
    for _ in 0..3 {
        let (child, _) = start(&dir.path().join("exofit.db"), &[]);
        let status = terminate(child);
        assert!(status.success(), "{status:?}");
    }
}
