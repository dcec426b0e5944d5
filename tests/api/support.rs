//! Shared by the API tests: start a server, talk to it, find fixtures.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use exofit::http::AppConfig;
use exofit::store::Store;
use reqwest::{Client, Response, StatusCode};
use serde_json::{Value, json};
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

/// A running server and the directory that holds its database.
pub struct TestApp {
    pub address: SocketAddr,
    pub client: Client,
    pub dir: tempfile::TempDir,
    stop: Option<oneshot::Sender<()>>,
    task: Option<JoinHandle<std::io::Result<()>>>,
}

/// A server over a fresh database.
pub async fn spawn_app() -> TestApp {
    spawn_app_in(
        tempfile::tempdir().expect("a temporary directory"),
        AppConfig::default(),
    )
    .await
}

/// A server over the database `exofit.db` in `dir` (kept, so a restart finds it).
pub async fn spawn_app_in(dir: tempfile::TempDir, mut config: AppConfig) -> TestApp {
    let store = Store::open(&dir.path().join("exofit.db"))
        .await
        .expect("the store opens");
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let address = listener.local_addr().unwrap();
    if config.web_dir == AppConfig::default().web_dir {
        config.web_dir = repository().join("web");
    }
    let (stop, stopped) = oneshot::channel::<()>();
    let task = tokio::spawn(async move {
        exofit::serve::serve(listener, store, &config, async {
            let _ = stopped.await;
        })
        .await
    });
    TestApp {
        address,
        client: Client::builder()
            .timeout(Duration::from_secs(60))
            .build()
            .unwrap(),
        dir,
        stop: Some(stop),
        task: Some(task),
    }
}

impl TestApp {
    pub fn url(&self, path: &str) -> String {
        format!("http://{}{path}", self.address)
    }

    /// Stops the server gracefully (the database is closed when this returns) and gives back
    /// its directory.
    pub async fn stop(mut self) -> tempfile::TempDir {
        self.stop.take().unwrap().send(()).unwrap();
        self.task.take().unwrap().await.unwrap().unwrap();
        let dir = tempfile::tempdir().unwrap();
        std::mem::replace(&mut self.dir, dir)
    }

    pub async fn get(&self, path: &str) -> Response {
        self.client.get(self.url(path)).send().await.unwrap()
    }

    pub async fn post_json(&self, path: &str, body: &Value) -> Response {
        self.client
            .post(self.url(path))
            .json(body)
            .send()
            .await
            .unwrap()
    }

    pub async fn patch_json(&self, path: &str, body: &Value, if_match: Option<&str>) -> Response {
        let mut request = self
            .client
            .patch(self.url(path))
            .header("content-type", "application/merge-patch+json")
            .body(body.to_string());
        if let Some(tag) = if_match {
            request = request.header("if-match", tag);
        }
        request.send().await.unwrap()
    }

    pub async fn delete(&self, path: &str, if_match: Option<&str>) -> Response {
        let mut request = self.client.delete(self.url(path));
        if let Some(tag) = if_match {
            request = request.header("if-match", tag);
        }
        request.send().await.unwrap()
    }

    pub async fn upload(&self, session_path: &str, query: &str, bytes: Vec<u8>) -> Response {
        self.client
            .post(self.url(&format!("{session_path}/recordings?{query}")))
            .header("content-type", "application/octet-stream")
            .body(bytes)
            .send()
            .await
            .unwrap()
    }

    /// Creates a patient; returns its path (`Location`).
    pub async fn create_patient(&self, identifier: &str) -> String {
        let response = self
            .post_json("/api/v1/patients", &json!({"identifier": identifier}))
            .await;
        assert_eq!(response.status(), StatusCode::CREATED);
        location(&response)
    }

    /// Creates a patient and a session; returns the session's path.
    pub async fn create_session(&self, identifier: &str) -> String {
        let patient = self.create_patient(identifier).await;
        let response = self
            .post_json(
                &format!("{patient}/sessions"),
                &json!({"date": "2026-03-14"}),
            )
            .await;
        assert_eq!(response.status(), StatusCode::CREATED);
        location(&response)
    }
}

pub fn location(response: &Response) -> String {
    response
        .headers()
        .get("location")
        .expect("a Location header")
        .to_str()
        .unwrap()
        .to_string()
}

pub fn etag(response: &Response) -> String {
    response
        .headers()
        .get("etag")
        .expect("an ETag header")
        .to_str()
        .unwrap()
        .to_string()
}

/// Asserts the answer is problem+json with `status` and the `type` ending in `kind`, and
/// returns its body.
pub async fn problem(response: Response, status: u16, kind: &str) -> Value {
    assert_eq!(response.status().as_u16(), status, "{response:?}");
    let content_type = response
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap().to_string());
    assert_eq!(content_type.as_deref(), Some("application/problem+json"));
    let body: Value = response.json().await.expect("a JSON body");
    assert_eq!(body["status"], status, "{body}");
    assert_eq!(body["type"], format!("urn:exofit:problem:{kind}"), "{body}");
    assert!(
        body["title"].as_str().is_some_and(|t| !t.is_empty()),
        "{body}"
    );
    assert!(
        body["detail"].as_str().is_some_and(|d| !d.is_empty()),
        "{body}"
    );
    body
}

/// The fields named in a problem's `errors`.
pub fn error_fields(problem: &Value) -> Vec<String> {
    problem["errors"]
        .as_array()
        .map(|errors| {
            errors
                .iter()
                .map(|e| e["field"].as_str().unwrap_or("").to_string())
                .collect()
        })
        .unwrap_or_default()
}

pub fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn fixture(name: &str) -> PathBuf {
    repository().join("tests/fixtures/recordings").join(name)
}

pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// What `exofit analyze FILE ARGS --json` prints, parsed.
pub fn cli_analysis(file: &Path, args: &[&str]) -> Value {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_exofit"))
        .arg("analyze")
        .arg(file)
        .args(args)
        .arg("--json")
        .output()
        .expect("the exofit binary runs");
    assert!(out.status.success(), "{out:?}");
    serde_json::from_slice(&out.stdout).expect("JSON")
}
