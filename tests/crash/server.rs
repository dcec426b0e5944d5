//! Server processes: started on a database file, killed with SIGKILL or stopped with SIGTERM.
//! Each start makes a new clinician API token once the server listens (`exofit token create`,
//! as an operator would), which the clients send ([`http_client`]).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Which server runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// `exofit serve`, the binary as shipped.
    Real,
    /// The store that answers before it commits (`broken_server`): only for the self-check.
    AckBeforeCommit,
}

/// A running server process (killed when dropped, so a failing test leaves none behind).
pub struct Server {
    child: Child,
    pub address: String,
    /// An API token (role clinician) of the database's clinic.
    pub token: String,
}

/// `exofit token create` on `db`: a new clinician token of its one clinic.
pub fn create_token(db: &Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_exofit"))
        .args([
            "token",
            "create",
            "--name",
            "crash test",
            "--role",
            "clinician",
            "--db",
        ])
        .arg(db)
        .output()
        .expect("exofit token create runs");
    assert!(out.status.success(), "exofit token create: {out:?}");
    let token = String::from_utf8(out.stdout).expect("the token is text");
    token.trim().to_string()
}

/// A client that sends `token` with every request.
pub fn http_client(token: &str, timeout: Duration) -> reqwest::Client {
    let mut value =
        reqwest::header::HeaderValue::from_str(&format!("Bearer {token}")).expect("a header");
    value.set_sensitive(true);
    let headers = reqwest::header::HeaderMap::from_iter([(reqwest::header::AUTHORIZATION, value)]);
    reqwest::Client::builder()
        .timeout(timeout)
        .default_headers(headers)
        .build()
        .unwrap()
}

pub fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Starts `variant` on `db`, listening on a free port; returns once it listens.
pub fn start(variant: Variant, db: &Path) -> Server {
    let mut command = match variant {
        Variant::Real => {
            let mut c = Command::new(env!("CARGO_BIN_EXE_exofit"));
            c.arg("serve")
                .env("EXOFIT_BIND", "127.0.0.1:0")
                .env("EXOFIT_DB", db)
                .env("EXOFIT_WEB", repository().join("web"))
                .env("RUST_LOG", "info")
                .env("NO_COLOR", "1");
            c
        }
        Variant::AckBeforeCommit => {
            let mut c = Command::new(std::env::current_exe().expect("the test binary's path"));
            c.args([
                crate::broken_server::TEST_NAME,
                "--exact",
                "--ignored",
                "--nocapture",
            ])
            .env(crate::broken_server::DB_VARIABLE, db);
            c
        }
    };
    let mut child = command
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("the server process starts");
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let address = loop {
        let line = lines
            .next()
            .expect("the server logs that it listens")
            .unwrap();
        if let Some(rest) = line.split("listening on http://").nth(1) {
            break rest.split('/').next().unwrap().to_string();
        }
    };
    // Keep draining the log so the server never blocks on a full pipe.
    std::thread::spawn(move || for _ in lines {});
    // Once it listens the file exists (the CLI acts only on an existing database).
    let token = create_token(db);
    Server {
        child,
        address,
        token,
    }
}

impl Server {
    /// SIGKILL: the process ends at once, whatever it was doing.
    pub fn kill(mut self) {
        self.child.kill().expect("SIGKILL is sent");
        self.child.wait().expect("the killed server is reaped");
    }

    /// SIGTERM, then the exit status (the test fails if it takes over 30 s).
    pub fn terminate(mut self) -> ExitStatus {
        let sent = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status;
            }
            assert!(
                Instant::now() < deadline,
                "the server did not stop within 30 s of SIGTERM"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}
