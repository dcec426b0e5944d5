//! The database: nothing lost across a restart, many clients at once, soft deletion keeps
//! rows, the settings the store insists on.

use exofit::http::AppConfig;
use exofit::store::Store;
use serde_json::{Value, json};

use crate::support::{fixture, location, read, spawn_app, spawn_app_in, strings_of};

#[tokio::test]
async fn a_restart_on_the_same_file_loses_nothing() {
    let app = spawn_app().await;
    let patient = app.create_patient("P1").await;
    let session = app
        .post_json(
            &format!("{patient}/sessions"),
            &json!({"date": "2026-04-01"}),
        )
        .await;
    let session = location(&session);
    let bytes = read(&fixture("layouts/opencap_rajagopal.mot"));
    let recording = app.upload(&session, "filename=t.mot", bytes.clone()).await;
    assert_eq!(recording.status(), 201);
    let recording = location(&recording);
    let patched = app
        .patch_json(&patient, &json!({"notes": "v2"}), None)
        .await;
    assert_eq!(patched.status(), 200);
    let before: Vec<Value> = {
        let mut all = Vec::new();
        for path in [&patient, &session, &recording] {
            all.push(app.get_json(path).await);
        }
        all
    };

    let dir = app.stop().await;
    let app = spawn_app_in(dir, AppConfig::default()).await;
    for (path, was) in [&patient, &session, &recording].into_iter().zip(&before) {
        let now: Value = app.get_json(path).await;
        assert_eq!(&now, was, "{path}");
    }
    let file = app
        .get(&format!("{recording}/file"))
        .await
        .bytes()
        .await
        .unwrap();
    assert_eq!(file.to_vec(), bytes);
}

const WINTER_QUERY: &str = "filename=w.csv&map=hip_flex_filt6Hz_deg%3Dhip_flexion_right&map=knee_flex_filt6Hz_deg%3Dknee_flexion_right";

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn many_clients_at_once_all_get_their_201_and_nothing_is_locked() {
    let app = std::sync::Arc::new(spawn_app().await);
    let session = app.create_session("uploads").await;
    let winter = read(&fixture("winter2009/sagittal_angles.csv"));
    let fitted = app.upload(&session, WINTER_QUERY, winter.clone()).await;
    assert_eq!(fitted.status(), 201);
    let fitted: Value = fitted.json().await.unwrap();
    let fits_path = format!("/api/v1/recordings/{}/fits", fitted["id"].as_str().unwrap());
    let mut tasks = Vec::new();
    // Fewer fits than the pool holds (one running per core, four per core waiting): all 201.
    for seed in 0..6 {
        let app = app.clone();
        let fits_path = fits_path.clone();
        tasks.push(tokio::spawn(async move {
            let body = json!({"side": "right", "thigh_mm": 314, "shank_mm": 417, "seed": seed});
            let r = app.post_json(&fits_path, &body).await;
            (r.status().as_u16(), r.text().await.unwrap())
        }));
    }
    for i in 0..32 {
        let app = app.clone();
        tasks.push(tokio::spawn(async move {
            let r = app
                .post_json(
                    "/api/v1/patients",
                    &json!({"identifier": format!("C-{i:02}"), "height_m": 1.7}),
                )
                .await;
            (r.status().as_u16(), r.text().await.unwrap())
        }));
    }
    for i in 0..8 {
        let app = app.clone();
        let session = session.clone();
        // Different bytes each: trailing blank lines, which the importer skips.
        let mut bytes = winter.clone();
        bytes.extend_from_slice("\n".repeat(i + 1).as_bytes());
        tasks.push(tokio::spawn(async move {
            let r = app.upload(&session, WINTER_QUERY, bytes).await;
            (r.status().as_u16(), r.text().await.unwrap())
        }));
    }
    let mut created = Vec::new();
    for task in tasks {
        let (status, body) = task.await.unwrap();
        assert_eq!(status, 201, "{body}");
        assert!(!body.contains("locked"), "{body}");
        let body: Value = serde_json::from_str(&body).unwrap();
        created.push(body["id"].as_str().unwrap().to_string());
    }
    let patients: Value = app.get_json("/api/v1/patients?limit=100").await;
    let listed: Vec<&str> = strings_of(&patients["items"], "id");
    let recordings: Value = app.get_json(&format!("{session}/recordings")).await;
    let listed_recordings: Vec<&str> = strings_of(&recordings["items"], "id");
    let fits: Value = app.get_json(&fits_path).await;
    let listed_fits: Vec<&str> = strings_of(&fits["items"], "id");
    assert_eq!(listed.len(), 33);
    assert_eq!(listed_recordings.len(), 9);
    assert_eq!(listed_fits.len(), 6);
    for id in &created {
        assert!(
            [&listed, &listed_recordings, &listed_fits]
                .iter()
                .any(|ids| ids.contains(&id.as_str())),
            "{id} answered 201 but is not listed"
        );
    }
}

#[tokio::test]
async fn soft_deletion_keeps_the_rows_and_the_file_has_its_settings() {
    let app = spawn_app().await;
    let patient = app.create_patient("P1").await;
    assert_eq!(app.delete(&patient, None).await.status(), 204);
    let dir = app.stop().await;
    let db = dir.path().join("exofit.db");
    let pool = sqlx::SqlitePool::connect(&format!("sqlite:{}", db.display()))
        .await
        .unwrap();
    let (count, deleted): (i64, i64) =
        sqlx::query_as("SELECT count(*), count(deleted_at) FROM patients")
            .fetch_one(&pool)
            .await
            .unwrap();
    assert_eq!((count, deleted), (1, 1));
    // WAL is a property of the file: it stays after the server closed it.
    let (journal,): (String,) = sqlx::query_as("PRAGMA journal_mode")
        .fetch_one(&pool)
        .await
        .unwrap();
    assert_eq!(journal, "wal");
    // So is the page size, chosen for MB-sized recordings.
    let (page_size,): (i64,) = sqlx::query_as("PRAGMA page_size")
        .fetch_one(&pool)
        .await
        .unwrap();
    assert_eq!(page_size, 16384);
    // Every patient row belongs to the default clinic.
    let (clinic,): (String,) = sqlx::query_as("SELECT clinic_id FROM patients")
        .fetch_one(&pool)
        .await
        .unwrap();
    assert_eq!(clinic, exofit::store::DEFAULT_CLINIC_ID);
    // The tables refuse what the API refuses, as a backstop.
    let refused = sqlx::query(
        "INSERT INTO patients (id, clinic_id, identifier, height_m, created_at, updated_at) \
         VALUES ('11111111-1111-4111-8111-111111111111', ?, 'P2', 172.0, 'now', 'now')",
    )
    .bind(exofit::store::DEFAULT_CLINIC_ID)
    .execute(&pool)
    .await;
    assert!(refused.is_err(), "a height of 172 m passed the CHECK");
    // Every table is STRICT: a value of the wrong type is refused, not stored.
    let (not_strict,): (i64,) = sqlx::query_as(
        "SELECT count(*) FROM pragma_table_list WHERE schema = 'main' \
         AND name IN ('clinics', 'patients', 'sessions', 'recordings', 'profiles', 'fits') \
         AND strict = 0",
    )
    .fetch_one(&pool)
    .await
    .unwrap();
    assert_eq!(not_strict, 0);
    pool.close().await;
}

#[tokio::test]
async fn a_database_that_cannot_be_opened_is_refused_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no/such/dir/exofit.db");
    let error = Store::open(&path).await.unwrap_err().to_string();
    assert!(error.contains("no/such/dir/exofit.db"), "{error}");
}
