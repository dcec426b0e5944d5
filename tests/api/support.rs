//! Shared by the API tests: start a server, talk to it, find fixtures.
//!
//! Every server starts with an admin API token of the default clinic (`TestApp::token`), and
//! `TestApp::client` sends it with every request, so a test about patients needs no
//! credentials of its own. The helpers at the end make the other actors: tokens of each role,
//! revoked and expired ones, another clinic's, a client without credentials.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use exofit::access::Role;
use exofit::http::AppConfig;
use exofit::store::{ClinicId, Store};
use reqwest::header::{AUTHORIZATION, HeaderMap, HeaderValue};
use reqwest::{Client, RequestBuilder, Response, StatusCode};
use serde_json::{Value, json};
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

/// A running server and the directory that holds its database.
pub struct TestApp {
    pub address: SocketAddr,
    /// Sends [`TestApp::token`] with every request.
    pub client: Client,
    pub dir: tempfile::TempDir,
    /// The server's store (the same pools): to make users and tokens as the CLI would.
    pub store: Store,
    /// The clinic the default client acts for: the default clinic.
    pub clinic: ClinicId,
    /// The default client's API token: an admin of [`TestApp::clinic`].
    pub token: String,
    /// That token's id (the audit trail's `token:ID`).
    pub token_id: String,
    stop: Option<oneshot::Sender<()>>,
    task: Option<JoinHandle<std::io::Result<()>>>,
}

/// A server over a fresh database.
pub async fn spawn_app() -> TestApp {
    spawn_app_with(AppConfig::default()).await
}

/// A server with `config` over a fresh database.
pub async fn spawn_app_with(config: AppConfig) -> TestApp {
    spawn_app_in(tempfile::tempdir().expect("a temporary directory"), config).await
}

/// A server over the database `exofit.db` in `dir` (kept, so a restart finds it).
pub async fn spawn_app_in(dir: tempfile::TempDir, mut config: AppConfig) -> TestApp {
    let store = Store::open(&dir.path().join("exofit.db"))
        .await
        .expect("the store opens");
    let clinic = ClinicId::default_clinic();
    let made = store
        .create_token(&clinic, "api tests", Role::Admin, None)
        .await
        .expect("the test token is made");
    let (token, token_id) = (made.secret, made.id);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let address = listener.local_addr().unwrap();
    if config.web_dir == AppConfig::default().web_dir {
        config.web_dir = repository().join("web");
    }
    let (stop, stopped) = oneshot::channel::<()>();
    let served = store.clone();
    let task = tokio::spawn(async move {
        exofit::serve::serve(listener, served, &config, async {
            let _ = stopped.await;
        })
        .await
    });
    TestApp {
        address,
        client: client_with(Some(&token)),
        dir,
        store,
        clinic,
        token,
        token_id,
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

    /// `GET path` with the client's own `x-request-id`.
    pub async fn get_with_request_id(&self, path: &str, id: &str) -> Response {
        let request = self.client.get(self.url(path)).header("x-request-id", id);
        request.send().await.unwrap()
    }

    /// The JSON body of `GET path`, whatever its status (the test asserts what it needs).
    pub async fn get_json(&self, path: &str) -> Value {
        self.get(path).await.json().await.unwrap()
    }

    /// `PUT path` without a body.
    pub async fn put_empty(&self, path: &str) -> Response {
        self.client.put(self.url(path)).send().await.unwrap()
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

/// The string `field` of each member of the array `list` (a list page's `items`, a
/// problem's `errors`).
pub fn strings_of<'a>(list: &'a Value, field: &str) -> Vec<&'a str> {
    list.as_array()
        .unwrap_or_else(|| panic!("not an array: {list}"))
        .iter()
        .map(|item| item[field].as_str().unwrap())
        .collect()
}

/// Asserts the answer is a 422 `validation` problem (as [`problem`]), and returns its body.
pub async fn validation(response: Response) -> Value {
    problem(response, 422, "validation").await
}

/// The fields named in a problem's `errors`, sorted.
pub fn sorted_error_fields(problem: &Value) -> Vec<String> {
    let mut fields = error_fields(problem);
    fields.sort();
    fields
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
    cli_file_json("analyze", file, args)
}

/// What `exofit SUBCOMMAND FILE ARGS --json` prints, parsed (success asserted).
pub fn cli_file_json(subcommand: &str, file: &Path, args: &[&str]) -> Value {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_exofit"))
        .arg(subcommand)
        .arg(file)
        .args(args)
        .arg("--json")
        .output()
        .expect("the exofit binary runs");
    assert!(out.status.success(), "{out:?}");
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// `exofit simulate` and `exofit dynamics` settings other than the defaults, as flags: the
/// body `{"geometry": {"FG": 100, "HI": 160.5}, "samples": 24, "crank_speed": -3.5,
/// "side": "right"}` says the same.
pub const SWEEP_FLAGS: [&str; 10] = [
    "--set",
    "FG=100",
    "--set",
    "HI=160.5",
    "--samples",
    "24",
    "--crank-speed",
    "-3.5",
    "--side",
    "right",
];

/// What `exofit SUBCOMMAND ARGS --format json` prints, parsed; or its exit status and stderr.
pub fn cli_json(subcommand: &str, args: &[&str]) -> Result<Value, (Option<i32>, String)> {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_exofit"))
        .arg(subcommand)
        .args(args)
        .args(["--format", "json"])
        .output()
        .expect("the exofit binary runs");
    if out.status.success() {
        Ok(serde_json::from_slice(&out.stdout).expect("JSON"))
    } else {
        Err((
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        ))
    }
}

/// A client sending `token` (`Authorization: Bearer ...`) with every request, or no
/// credentials at all.
pub fn client_with(token: Option<&str>) -> Client {
    let mut headers = HeaderMap::new();
    if let Some(token) = token {
        let mut value = HeaderValue::from_str(&format!("Bearer {token}")).expect("a header");
        value.set_sensitive(true);
        headers.insert(AUTHORIZATION, value);
    }
    Client::builder()
        .timeout(Duration::from_secs(60))
        .default_headers(headers)
        .build()
        .unwrap()
}

impl TestApp {
    /// A client without credentials.
    pub fn anonymous(&self) -> Client {
        client_with(None)
    }

    /// `GET path` without credentials.
    pub async fn get_anonymously(&self, path: &str) -> Response {
        self.anonymous().get(self.url(path)).send().await.unwrap()
    }

    /// A new API token of this clinic with `role`.
    pub async fn new_token(&self, role: Role) -> String {
        self.token_in(&self.clinic, role, None).await
    }

    /// A new token of `clinic` with `role`, expiring after `expires_days` (`Some(0)`: already
    /// expired).
    pub async fn token_in(
        &self,
        clinic: &ClinicId,
        role: Role,
        expires_days: Option<u32>,
    ) -> String {
        self.store
            .create_token(
                clinic,
                &format!("{} token", role.as_str()),
                role,
                expires_days,
            )
            .await
            .expect("the token is made")
            .secret
    }

    /// A token of this clinic that has been revoked.
    pub async fn revoked_token(&self, role: Role) -> String {
        let token = self
            .store
            .create_token(&self.clinic, "revoked", role, None)
            .await
            .expect("the token is made");
        assert!(
            self.store
                .revoke_token(Some(&self.clinic), &token.id)
                .await
                .expect("the token is revoked"),
            "the new token is found"
        );
        token.secret
    }

    /// A token of this clinic that has already expired.
    pub async fn expired_token(&self, role: Role) -> String {
        self.token_in(&self.clinic, role, Some(0)).await
    }

    /// A new clinic (named `name`), and a token of it with `role`.
    pub async fn other_clinic_token(&self, name: &str, role: Role) -> (ClinicId, String) {
        let clinic = self
            .store
            .create_clinic(name)
            .await
            .expect("the clinic is made");
        let token = self.token_in(&clinic, role, None).await;
        (clinic, token)
    }
}

/// The password of the users the tests make, and its argon2id hash (made once: hashing is
/// deliberately slow).
pub const TEST_PASSWORD: &str = "correct horse battery staple 9";

pub fn test_password_hash() -> &'static str {
    static HASH: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HASH.get_or_init(|| exofit::accounts::password::hash(TEST_PASSWORD))
}

/// A user signed in on the page: the two cookies' values.
pub struct SignedIn {
    /// The `exofit_session` cookie's value.
    pub session: String,
    /// The `exofit_csrf` cookie's value, which state-changing requests send in `X-CSRF-Token`.
    pub csrf_token: String,
}

impl SignedIn {
    /// The `Cookie` header the page sends.
    pub fn cookie_header(&self) -> String {
        format!(
            "exofit_session={}; exofit_csrf={}",
            self.session, self.csrf_token
        )
    }

    /// `request` with the cookies, and the CSRF header (as the page sends it on changes).
    pub fn send(&self, request: RequestBuilder) -> RequestBuilder {
        request
            .header("cookie", self.cookie_header())
            .header("x-csrf-token", &self.csrf_token)
    }

    /// The session a sign-in (or setup) answer begins: its two cookies, the CSRF one also in
    /// the body's `csrf_token`.
    pub async fn from_answer(response: Response) -> SignedIn {
        let session = set_cookie(&response, "exofit_session").unwrap().value;
        let csrf_token = set_cookie(&response, "exofit_csrf").unwrap().value;
        let body: Value = response.json().await.unwrap();
        assert_eq!(body["csrf_token"], csrf_token.as_str());
        SignedIn {
            session,
            csrf_token,
        }
    }
}

/// One cookie of a `Set-Cookie` answer: its value and attributes.
#[derive(Debug)]
pub struct SetCookie {
    pub value: String,
    pub attributes: Vec<String>,
}

impl SetCookie {
    pub fn has(&self, attribute: &str) -> bool {
        self.attributes
            .iter()
            .any(|a| a.eq_ignore_ascii_case(attribute))
    }
}

/// The cookie `name` that `response` sets, if it sets it.
pub fn set_cookie(response: &Response, name: &str) -> Option<SetCookie> {
    response
        .headers()
        .get_all("set-cookie")
        .iter()
        .map(|v| v.to_str().unwrap())
        .find_map(|v| {
            let mut parts = v.split(';').map(str::trim);
            let (n, value) = parts.next()?.split_once('=')?;
            (n == name).then(|| SetCookie {
                value: value.to_string(),
                attributes: parts.map(str::to_string).collect(),
            })
        })
}

impl TestApp {
    /// A new user `name` of this clinic with `role` and `password` (hashed here: a password of
    /// the test's own), made through the store as `exofit user add` makes one; its id.
    pub async fn add_user(&self, name: &str, role: Role, password: &str) -> String {
        self.store
            .create_user(
                &self.clinic,
                name,
                role,
                &exofit::accounts::password::hash(password),
            )
            .await
            .expect("the user is made")
    }

    /// What `POST /api/v1/auth/sign-in` answers for `name` and `password`, sent without
    /// credentials.
    pub async fn sign_in_response(&self, name: &str, password: &str) -> Response {
        self.anonymous()
            .post(self.url("/api/v1/auth/sign-in"))
            .json(&json!({"name": name, "password": password}))
            .send()
            .await
            .unwrap()
    }

    /// Signs `name` in through the API (200 asserted); the page's session.
    pub async fn sign_in(&self, name: &str, password: &str) -> SignedIn {
        let response = self.sign_in_response(name, password).await;
        assert_eq!(response.status(), StatusCode::OK, "{response:?}");
        SignedIn::from_answer(response).await
    }

    /// `GET /api/v1/auth/me` with `session`'s cookies.
    pub async fn me(&self, session: &SignedIn) -> Response {
        session
            .send(self.anonymous().get(self.url("/api/v1/auth/me")))
            .send()
            .await
            .unwrap()
    }
}

impl TestApp {
    /// A new user `name` of this clinic with `role` ([`TEST_PASSWORD`]), and a session of
    /// theirs begun through the store (as signing in does, without the sign-in limits).
    pub async fn signed_in(&self, name: &str, role: Role) -> SignedIn {
        let user_id = self
            .store
            .create_user(&self.clinic, name, role, test_password_hash())
            .await
            .expect("the user is made");
        let session = self
            .store
            .create_web_session(
                &user_id,
                exofit::store::SessionLimits {
                    idle: Duration::from_secs(3600),
                    absolute: Duration::from_secs(12 * 3600),
                },
            )
            .await
            .expect("the session begins");
        SignedIn {
            session: session.secret,
            csrf_token: session.csrf_token,
        }
    }
}

/// A plain connection to the test server's database file.
pub async fn raw_database(app: &TestApp) -> sqlx::SqlitePool {
    let options = sqlx::sqlite::SqliteConnectOptions::new()
        .filename(app.dir.path().join("exofit.db"))
        .busy_timeout(std::time::Duration::from_secs(10));
    sqlx::sqlite::SqlitePoolOptions::new()
        .max_connections(1)
        .connect_with(options)
        .await
        .unwrap()
}

/// The real `exofit serve` as a process, with `args` after `serve`, over `exofit.db` in `dir`
/// and the repository's page, its log at `rust_log`; stdout (what it prints: the setup link)
/// and stderr (the log) piped.
pub fn serve_process(dir: &Path, args: &[&str], rust_log: &str) -> std::process::Child {
    use std::process::{Command, Stdio};
    Command::new(env!("CARGO_BIN_EXE_exofit"))
        .arg("serve")
        .args(args)
        .env("EXOFIT_DB", dir.join("exofit.db"))
        .env("EXOFIT_WEB", repository().join("web"))
        .env("RUST_LOG", rust_log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}
