//! The writes: client tasks creating patients and sessions, uploading recordings and fitting
//! them, each acknowledged write (a 2xx answer whose body was read in full) kept in [`Acked`].

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde_json::{Value, json};

use crate::server::{http_client, repository};

/// The Winter fixture's columns mapped to the right leg (as `tests/api/fits.rs` uploads it).
const WINTER_QUERY: &str = "filename=w.csv&map=hip_flex_filt6Hz_deg%3Dhip_flexion_right\
                            &map=knee_flex_filt6Hz_deg%3Dknee_flexion_right";

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    Patient,
    Session,
    Recording,
    Fit,
}

/// A write the server acknowledged: where it lives and what the answer said.
#[derive(Debug, Clone)]
pub struct Ack {
    pub kind: Kind,
    pub path: String,
    pub etag: String,
    pub body: Value,
}

/// Every acknowledged write not yet found lost, and the refusals seen (status: count).
#[derive(Debug, Default)]
pub struct Acked {
    pub all: Vec<Ack>,
    pub refused: BTreeMap<u16, usize>,
}

impl Acked {
    fn pick(&self, kind: Kind, rng: &mut Rng) -> Option<String> {
        let of_kind: Vec<&Ack> = self.all.iter().filter(|a| a.kind == kind).collect();
        if of_kind.is_empty() {
            return None;
        }
        Some(
            of_kind[rng.below(of_kind.len() as u64) as usize]
                .path
                .clone(),
        )
    }
}

/// SplitMix64: small, seeded, the same sequence on every machine.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Writes until `stop` is set or the server stops answering; returns how many it got
/// acknowledged. `name` makes its patients' identifiers unique; `token` is the server's.
pub async fn client(
    address: String,
    token: String,
    name: String,
    mut rng: Rng,
    acked: Arc<Mutex<Acked>>,
    stop: Arc<AtomicBool>,
) -> usize {
    let http = http_client(&token, Duration::from_secs(30));
    let winter = std::fs::read(
        repository().join("tests/fixtures/recordings/winter2009/sagittal_angles.csv"),
    )
    .expect("the Winter fixture");
    let url = |path: &str| format!("http://{address}{path}");
    let mut count = 0;
    let mut n = 0;
    while !stop.load(Ordering::SeqCst) {
        n += 1;
        let roll = rng.below(100);
        let parents = {
            let acked = acked.lock().unwrap();
            let mut pick = Rng::new(rng.next());
            (
                acked.pick(Kind::Patient, &mut pick),
                acked.pick(Kind::Session, &mut pick),
                acked.pick(Kind::Recording, &mut pick),
            )
        };
        let (kind, request) = match (roll, parents.0, parents.1, parents.2) {
            (0..30, _, _, Some(recording)) => (
                Kind::Fit,
                http.post(url(&format!("{recording}/fits"))).json(&json!({
                    "side": "right", "thigh_mm": 314, "shank_mm": 417,
                    "seed": rng.below(4) + 1,
                })),
            ),
            (30..60, _, Some(session), _) => {
                // Different bytes each time (trailing blank lines, which the importer skips);
                // a repeat in the same session answers 409, which is not acknowledged.
                let mut bytes = winter.clone();
                bytes.extend_from_slice("\n".repeat(rng.below(16) as usize + 1).as_bytes());
                (
                    Kind::Recording,
                    http.post(url(&format!("{session}/recordings?{WINTER_QUERY}")))
                        .header("content-type", "application/octet-stream")
                        .body(bytes),
                )
            }
            (60..80, Some(patient), _, _) => (
                Kind::Session,
                http.post(url(&format!("{patient}/sessions"))).json(&json!({
                    "date": "2026-03-14", "notes": format!("{name}-{n}"),
                })),
            ),
            _ => (
                Kind::Patient,
                http.post(url("/api/v1/patients")).json(&json!({
                    "identifier": format!("{name}-{n}"),
                    "height_m": 1.5 + rng.below(50) as f64 / 100.0,
                })),
            ),
        };
        // No answer: the server was killed with this request in flight.
        let Ok(response) = request.send().await else {
            break;
        };
        let status = response.status();
        if !status.is_success() {
            *acked
                .lock()
                .unwrap()
                .refused
                .entry(status.as_u16())
                .or_default() += 1;
            let _ = response.bytes().await;
            continue;
        }
        let header = |name: &str| {
            response
                .headers()
                .get(name)
                .and_then(|v| v.to_str().ok())
                .unwrap_or("")
                .to_string()
        };
        let (path, etag) = (header("location"), header("etag"));
        // A body cut short by the kill is no acknowledgement.
        let Ok(body) = response.json::<Value>().await else {
            break;
        };
        assert!(
            !path.is_empty() && !etag.is_empty(),
            "a 2xx without Location or ETag: {body}"
        );
        acked.lock().unwrap().all.push(Ack {
            kind,
            path,
            etag,
            body,
        });
        count += 1;
    }
    count
}
