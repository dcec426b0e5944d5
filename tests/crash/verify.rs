//! The checks: after a kill, the file itself (`PRAGMA integrity_check`, read-only); after the
//! restart, every acknowledged write read back, and the whole tree walked through the lists.

use std::collections::HashMap;
use std::path::Path;
use std::str::FromStr;

use serde_json::Value;
use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{ConnectOptions, Connection};

use crate::workload::Acked;

/// What the checks found wrong, each entry one sentence naming the resource.
#[derive(Debug, Default)]
pub struct Findings {
    /// Acknowledged, then not there after a restart.
    pub lost: Vec<String>,
    /// Acknowledged, there, but with another body or ETag.
    pub changed: Vec<String>,
    /// Visible but incomplete: a recording without its analysis or bytes, a fit without
    /// its result, a list item that its own read disagrees with.
    pub half_written: Vec<String>,
    /// The lists and the file disagree, or the file is damaged.
    pub inconsistent: Vec<String>,
}

impl Findings {
    pub fn is_empty(&self) -> bool {
        self.lost.is_empty()
            && self.changed.is_empty()
            && self.half_written.is_empty()
            && self.inconsistent.is_empty()
    }
}

/// The file after a kill: its integrity, and the rows a client may see.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileState {
    pub integrity: String,
    /// Patients, sessions, recordings and fits not deleted.
    pub visible: (i64, i64, i64, i64),
}

/// Opens the killed server's file read-only (SQLite recovers the WAL's committed
/// transactions for the reader) and checks it.
pub async fn file_state(db: &Path) -> FileState {
    let mut conn = SqliteConnectOptions::from_str("sqlite:")
        .unwrap()
        .filename(db)
        .read_only(true)
        .connect()
        .await
        .expect("the killed server's database opens read-only");
    let (integrity,): (String,) = sqlx::query_as("PRAGMA integrity_check")
        .fetch_one(&mut conn)
        .await
        .unwrap();
    let visible = sqlx::query_as(
        "SELECT (SELECT count(*) FROM patients WHERE deleted_at IS NULL), \
         (SELECT count(*) FROM sessions WHERE deleted_at IS NULL), \
         (SELECT count(*) FROM recordings WHERE deleted_at IS NULL), \
         (SELECT count(*) FROM fits WHERE deleted_at IS NULL)",
    )
    .fetch_one(&mut conn)
    .await
    .unwrap();
    conn.close().await.unwrap();
    FileState { integrity, visible }
}

/// What one read answered.
struct Read {
    status: u16,
    etag: String,
    body: Value,
}

async fn get(http: &reqwest::Client, address: &str, path: &str) -> Read {
    let response = http
        .get(format!("http://{address}{path}"))
        .send()
        .await
        .unwrap_or_else(|e| panic!("GET {path}: {e}"));
    let status = response.status().as_u16();
    let etag = response
        .headers()
        .get("etag")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    let bytes = response.bytes().await.unwrap();
    let body = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
    Read { status, etag, body }
}

/// Every item of a list, page by page.
async fn list_all(http: &reqwest::Client, address: &str, path: &str) -> Vec<Value> {
    let mut items = Vec::new();
    let mut cursor: Option<String> = None;
    loop {
        let page = match &cursor {
            None => format!("{path}?limit=100"),
            Some(c) => format!("{path}?limit=100&cursor={c}"),
        };
        let read = get(http, address, &page).await;
        assert_eq!(read.status, 200, "GET {page}: {}", read.body);
        items.extend(read.body["items"].as_array().cloned().unwrap_or_default());
        match read.body["next_cursor"].as_str() {
            Some(c) => cursor = Some(c.to_string()),
            None => return items,
        }
    }
}

/// Reads a listed item on its own: it must answer 200 at the version the list shows.
async fn read_item(
    http: &reqwest::Client,
    address: &str,
    kind: &str,
    item: &Value,
    seen: &mut HashMap<String, Read>,
    findings: &mut Findings,
) -> String {
    let id = item["id"].as_str().expect("a listed item has an id");
    let path = format!("/api/v1/{kind}/{id}");
    let read = get(http, address, &path).await;
    if read.status != 200 {
        findings.half_written.push(format!(
            "{path} is listed but its read answers {}",
            read.status
        ));
    } else if read.etag != format!("\"{}\"", item["version"]) {
        findings.half_written.push(format!(
            "{path}: listed at version {}, read with ETag {}",
            item["version"], read.etag
        ));
    }
    seen.insert(path.clone(), read);
    path
}

/// Reads everything back from the restarted server at `address` (with its `token`): returns
/// how many acknowledged writes were checked. Lost writes are dropped from `acked` once
/// reported.
pub async fn after_restart(
    address: &str,
    token: &str,
    acked: &mut Acked,
    file: Option<&FileState>,
    findings: &mut Findings,
) -> usize {
    let http = crate::server::http_client(token, std::time::Duration::from_secs(60));
    // Path -> what its own read answered, for everything the lists show.
    let mut seen: HashMap<String, Read> = HashMap::new();
    let mut counts = (0i64, 0i64, 0i64, 0i64);
    for patient in list_all(&http, address, "/api/v1/patients").await {
        counts.0 += 1;
        let patient = read_item(&http, address, "patients", &patient, &mut seen, findings).await;
        for session in list_all(&http, address, &format!("{patient}/sessions")).await {
            counts.1 += 1;
            let session =
                read_item(&http, address, "sessions", &session, &mut seen, findings).await;
            for recording in list_all(&http, address, &format!("{session}/recordings")).await {
                counts.2 += 1;
                let size = recording["size_bytes"].as_u64();
                let recording = read_item(
                    &http,
                    address,
                    "recordings",
                    &recording,
                    &mut seen,
                    findings,
                )
                .await;
                if !seen[&recording].body["analysis"].is_object() {
                    findings
                        .half_written
                        .push(format!("{recording} has no analysis"));
                }
                let file = http
                    .get(format!("http://{address}{recording}/file"))
                    .send()
                    .await
                    .unwrap();
                let status = file.status().as_u16();
                let bytes = file.bytes().await.unwrap();
                if status != 200 || Some(bytes.len() as u64) != size {
                    findings.half_written.push(format!(
                        "{recording}/file answers {status} with {} bytes, listed {size:?}",
                        bytes.len()
                    ));
                }
                for fit in list_all(&http, address, &format!("{recording}/fits")).await {
                    counts.3 += 1;
                    let fit = read_item(&http, address, "fits", &fit, &mut seen, findings).await;
                    if !seen[&fit].body["result"].is_object() {
                        findings.half_written.push(format!("{fit} has no result"));
                    }
                }
            }
        }
    }
    if let Some(file) = file
        && counts != file.visible
    {
        findings.inconsistent.push(format!(
            "the lists show {counts:?} (patients, sessions, recordings, fits), the file holds {:?}",
            file.visible
        ));
    }
    let mut checked = 0;
    let mut lost = Vec::new();
    for (i, ack) in acked.all.iter().enumerate() {
        checked += 1;
        match seen.get(&ack.path) {
            Some(read) if read.status == 200 => {
                if read.etag != ack.etag || read.body != ack.body {
                    findings.changed.push(format!(
                        "{}: acknowledged with ETag {} and {}, now ETag {} and {}",
                        ack.path, ack.etag, ack.body, read.etag, read.body
                    ));
                }
            }
            Some(_) => {} // reported above as half written
            None => {
                let read = get(&http, address, &ack.path).await;
                if read.status == 200 {
                    findings
                        .inconsistent
                        .push(format!("{} can be read but no list shows it", ack.path));
                } else {
                    findings.lost.push(format!(
                        "{} ({:?}) was acknowledged, and after the restart answers {}",
                        ack.path, ack.kind, read.status
                    ));
                    lost.push(i);
                }
            }
        }
    }
    for i in lost.into_iter().rev() {
        acked.all.remove(i);
    }
    checked
}
