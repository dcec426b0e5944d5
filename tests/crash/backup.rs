//! `exofit backup --db PATH OUT`: taken while clients write to the running server, the copy
//! served by a new server holds every write acknowledged before the backup began, unchanged;
//! and the refusals (exit status 2, the file named).

use std::path::Path;
use std::process::{Command, Output};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::server::{Variant, start};
use crate::verify::{Findings, after_restart};
use crate::workload::{Acked, Kind, Rng, client};

const KINDS: [Kind; 4] = [Kind::Patient, Kind::Session, Kind::Recording, Kind::Fit];

fn backup(db: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_exofit"))
        .arg("backup")
        .arg("--db")
        .arg(db)
        .arg(out)
        .output()
        .expect("exofit backup runs")
}

/// Starts `clients` writing to the server at `address` (with its `token`).
fn write_from(
    address: &str,
    token: &str,
    clients: usize,
    seed: u64,
    acked: &Arc<Mutex<Acked>>,
    stop: &Arc<AtomicBool>,
) -> Vec<tokio::task::JoinHandle<usize>> {
    (0..clients)
        .map(|c| {
            tokio::spawn(client(
                address.to_string(),
                token.to_string(),
                format!("B{seed}-C{c}"),
                Rng::new(seed * 100 + c as u64),
                acked.clone(),
                stop.clone(),
            ))
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_backup_taken_under_writes_restores_everything_acknowledged_before_it() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("exofit.db");
    let copy = dir.path().join("copy.db");
    let server = start(Variant::Real, &db);

    // Some data first, every kind of it.
    let acked = Arc::new(Mutex::new(Acked::default()));
    let stop = Arc::new(AtomicBool::new(false));
    let writers = write_from(&server.address, &server.token, 3, 1, &acked, &stop);
    // Until every kind has been acknowledged (not a fixed time: a loaded machine is slower),
    // for at most a minute; the assertion below says which kind is missing if one is.
    let every_kind = || {
        let acked = acked.lock().unwrap();
        KINDS
            .iter()
            .all(|kind| acked.all.iter().any(|a| a.kind == *kind))
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while !every_kind() && Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    stop.store(true, Ordering::SeqCst);
    for w in writers {
        w.await.unwrap();
    }
    let before = std::mem::take(&mut acked.lock().unwrap().all);
    for kind in KINDS {
        assert!(
            before.iter().any(|a| a.kind == kind),
            "no {kind:?} written before the backup"
        );
    }

    // The backup, while three clients keep writing.
    let stop = Arc::new(AtomicBool::new(false));
    let writers = write_from(&server.address, &server.token, 3, 2, &acked, &stop);
    tokio::time::sleep(Duration::from_millis(200)).await;
    let out = {
        let (db, copy) = (db.clone(), copy.clone());
        tokio::task::spawn_blocking(move || backup(&db, &copy))
            .await
            .unwrap()
    };
    stop.store(true, Ordering::SeqCst);
    let mut during = 0;
    for w in writers {
        during += w.await.unwrap();
    }
    assert!(out.status.success(), "{out:?}");
    assert!(during > 0, "nothing was written while the backup ran");
    let printed = String::from_utf8(out.stdout).unwrap();
    assert!(printed.contains(&copy.display().to_string()), "{printed}");
    assert!(printed.contains("integrity ok"), "{printed}");
    let status = server.terminate();
    assert!(status.success(), "{status:?}");

    // Restore: a server on the copy has everything acknowledged before the backup began.
    let restored = start(Variant::Real, &copy);
    let mut expected = Acked {
        all: before.clone(),
        ..Acked::default()
    };
    let mut findings = Findings::default();
    let checked = after_restart(
        &restored.address,
        &restored.token,
        &mut expected,
        None,
        &mut findings,
    )
    .await;
    assert_eq!(checked, before.len());
    assert!(findings.is_empty(), "{findings:#?}");
    let status = restored.terminate();
    assert!(status.success(), "{status:?}");
}

/// Asserts `exofit backup` refused (exit status 2) with a message naming `what` and saying
/// `why`.
fn assert_refused(out: &std::process::Output, what: &str, why: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(stderr.contains(what) && stderr.contains(why), "{stderr}");
}

#[test]
fn backup_refuses_a_missing_database_an_existing_out_and_a_missing_directory() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.db");
    assert_refused(
        &backup(&missing, &dir.path().join("copy.db")),
        "missing.db",
        "does not exist",
    );
    assert!(!dir.path().join("copy.db").exists());

    // A real database, so only OUT is wrong below.
    let db = dir.path().join("exofit.db");
    start(Variant::Real, &db).kill();
    let taken = dir.path().join("taken.db");
    std::fs::write(&taken, b"keep me").unwrap();
    assert_refused(&backup(&db, &taken), "taken.db", "already exists");
    assert_eq!(std::fs::read(&taken).unwrap(), b"keep me");

    assert_refused(
        &backup(&db, &dir.path().join("no/such/dir/copy.db")),
        "no/such/dir",
        "does not exist",
    );
}
