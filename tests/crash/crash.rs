//! The crash test: `exofit serve` under concurrent writes, killed with SIGKILL at seeded random
//! moments; after each kill the file is checked, and after each restart everything
//! acknowledged is read back. Its self-check runs the same harness against a server that
//! answers before it commits, and must find the loss.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::server::{Server, Variant, start};
use crate::verify::{FileState, Findings, after_restart, file_state};
use crate::workload::{Acked, Kind, Rng, client};

/// Client tasks writing at once.
const CLIENTS: usize = 4;

/// The kill schedule's seed: `EXOFIT_CRASH_SEED` to explore others, the same by default.
fn seed() -> u64 {
    std::env::var("EXOFIT_CRASH_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(9)
}

/// What a run did and found.
#[derive(Debug)]
struct Report {
    kills: usize,
    /// Acknowledged writes read back, summed over the restarts.
    checks: usize,
    /// Acknowledged writes at the end, by kind (lost ones not counted).
    acknowledged: Vec<(Kind, usize)>,
    refused: std::collections::BTreeMap<u16, usize>,
    findings: Findings,
}

/// `kills` times: start `variant` on the same file, read everything back, write from
/// [`CLIENTS`] tasks for a random 100–700 ms, SIGKILL, check the file. Then a last restart
/// reads everything back once more.
async fn run(variant: Variant, kills: usize, seed: u64) -> Report {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("exofit.db");
    let mut acked = Acked::default();
    let mut findings = Findings::default();
    let mut rng = Rng::new(seed);
    let mut file = None;
    let mut checks = 0;
    for cycle in 0..kills {
        let server = start(variant, &db);
        checks += check_after_restart(&server, &mut acked, file.as_ref(), &mut findings).await;
        let shared = Arc::new(Mutex::new(std::mem::take(&mut acked)));
        let stop = Arc::new(AtomicBool::new(false));
        let clients: Vec<_> = (0..CLIENTS)
            .map(|c| {
                tokio::spawn(client(
                    server.address.clone(),
                    server.token.clone(),
                    format!("K{cycle}-C{c}"),
                    Rng::new(rng.next()),
                    shared.clone(),
                    stop.clone(),
                ))
            })
            .collect();
        tokio::time::sleep(Duration::from_millis(100 + rng.below(600))).await;
        server.kill();
        stop.store(true, Ordering::SeqCst);
        for c in clients {
            c.await.unwrap();
        }
        acked = Arc::try_unwrap(shared).unwrap().into_inner().unwrap();
        let state = file_state(&db).await;
        if state.integrity != "ok" {
            findings.inconsistent.push(format!(
                "after kill {}: integrity_check answered {:?}",
                cycle + 1,
                state.integrity
            ));
        }
        file = Some(state);
    }
    let server = start(variant, &db);
    checks += check_after_restart(&server, &mut acked, file.as_ref(), &mut findings).await;
    if variant == Variant::Real {
        let status = server.terminate();
        assert!(status.success(), "{status:?}");
    } else {
        server.kill();
    }
    let acknowledged = [Kind::Patient, Kind::Session, Kind::Recording, Kind::Fit]
        .into_iter()
        .map(|k| (k, acked.all.iter().filter(|a| a.kind == k).count()))
        .collect();
    Report {
        kills,
        checks,
        acknowledged,
        refused: acked.refused,
        findings,
    }
}

/// [`after_restart`] against the restarted `server`: the checks it made.
async fn check_after_restart(
    server: &Server,
    acked: &mut Acked,
    file: Option<&FileState>,
    findings: &mut Findings,
) -> usize {
    after_restart(&server.address, &server.token, acked, file, findings).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_under_concurrent_writes_loses_no_acknowledged_write() {
    let started = Instant::now();
    let seed = seed();
    let report = run(Variant::Real, 25, seed).await;
    eprintln!(
        "crash test (seed {seed}): {} kills, {} acknowledged writes read back, {:?} at the end, \
         refused {:?}, {:.1} s",
        report.kills,
        report.checks,
        report.acknowledged,
        report.refused,
        started.elapsed().as_secs_f64()
    );
    assert!(report.findings.is_empty(), "{:#?}", report.findings);
    // The run wrote something of every kind, or it proved nothing.
    for (kind, count) in &report.acknowledged {
        assert!(*count > 0, "no {kind:?} was acknowledged: {report:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn self_check_a_server_acknowledging_before_its_commit_is_caught_losing_writes() {
    let seed = seed();
    let report = run(Variant::AckBeforeCommit, 5, seed).await;
    eprintln!(
        "self-check (seed {seed}): {} kills, {} acknowledged writes read back, {} found lost, \
         first: {:?}",
        report.kills,
        report.checks,
        report.findings.lost.len(),
        report.findings.lost.first()
    );
    assert!(
        !report.findings.lost.is_empty(),
        "the harness found no lost write in a server that answers before it commits: {report:?}"
    );
}
